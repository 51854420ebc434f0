// The host of entry_function.ces: cesc emitted no main() (--entry robot_program), so this one
// runs the program through the runtime's wrapper, as the emitted main() would.
#include <ces/program.hpp>

#include <fmt/core.h>

int robot_program();

int main(int argc, char** argv) {
  fmt::print("host\n");
  return ces::run_program(argc, argv, robot_program);
}
