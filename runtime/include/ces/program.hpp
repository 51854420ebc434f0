// The program wrapper (spec §6): cesc renames a CES program's `main` and emits a real `main`
// that calls ces::run_program, which parses the common flags before the program runs:
//
//   --seed N      restart the random engine from N (same seed and flags: the same output)
//   --samples N   the sample count N of sampled distributions (config().samples)
//   --train       training mode (ces::training())
//   --help        print the flags and exit 0
//   --            everything after it is the program's own: ces::args()
//
// An unknown flag, a stray argument or a malformed value is an error: one line on standard
// error, exit status 2. An exception escaping the program is reported on one line, exit 1.
//   --time S      simulated seconds for a robot program; then it ends cleanly (exit 0)
//   --weights F   approximators' parameters: loaded at start, saved at the end of a --train run
//   --trace F     every simulator cycle as JSON lines (docs/simulator.md)
//   --report F    the run's report, one JSON object (spec §6 keys)
#pragma once

#include <string>
#include <vector>

namespace ces {

// Parses the flags, then runs user_main and returns its status.
int run_program(int argc, char** argv, int (*user_main)());
// The same for `int main(int argc, char** argv)`: the program sees argv[0] and ces::args().
int run_program(int argc, char** argv, int (*user_main)(int, char**));

// The arguments after `--`.
const std::vector<std::string>& args();

// Training mode (spec §5): set by --train or set_training().
bool training();
void set_training(bool on);

} // namespace ces
