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
//   --snapshots DIR, --snapshot-every N, --replay DIR, --stop-at CYCLE|TIMEs
//                 record a run's snapshots, replay it to a cycle (docs/debugging.md, replay.hpp)
// and the program's own flags (program_flag below).
#pragma once

#include <ces/config.hpp>

#include <string>
#include <type_traits>
#include <vector>

namespace ces {

namespace detail {
enum class flag_kind { text, number, integer, toggle };
struct flag_entry {
  std::string name, help;
  flag_kind kind;
  void* value;
  bool* given;
  bool required;
};
void register_flag(const flag_entry& entry);
} // namespace detail

// A program's own flag, parsed with the common flags and listed by --help. Declared at namespace
// scope, so that it exists before run_program reads the command line:
//   ces::program_flag<std::string> logFile("--log", "the CARMEN log to localize in", "", true);
// A flag that is not given keeps its default; a required one that is missing is an error (exit
// 2, like an unknown flag). T: std::string, double, long long, or bool (a switch without value).
// The object registers its own address: it can be neither copied nor moved.
template <class T>
class program_flag {
  static_assert(std::is_same_v<T, std::string> || std::is_same_v<T, double> ||
                    std::is_same_v<T, long long> || std::is_same_v<T, bool>,
                "program_flag<T>: T is std::string, double, long long or bool");

public:
  program_flag(std::string name, std::string help, T fallback = T{}, bool required = false)
      : value_(std::move(fallback)) {
    constexpr detail::flag_kind kind = std::is_same_v<T, std::string> ? detail::flag_kind::text
                                       : std::is_same_v<T, double>    ? detail::flag_kind::number
                                       : std::is_same_v<T, long long> ? detail::flag_kind::integer
                                                                      : detail::flag_kind::toggle;
    detail::register_flag({std::move(name), std::move(help), kind, &value_, &given_, required});
  }
  program_flag(const program_flag&) = delete;
  program_flag& operator=(const program_flag&) = delete;

  const T& operator*() const { return value_; }
  const T* operator->() const { return &value_; }
  operator const T&() const { return value_; }
  bool given() const { return given_; }

private:
  T value_;
  bool given_ = false;
};

// Parses the flags, then runs user_main and returns its status.
int run_program(int argc, char** argv, int (*user_main)());
// The same for `int main(int argc, char** argv)`: the program sees argv[0] and ces::args().
int run_program(int argc, char** argv, int (*user_main)(int, char**));

// The arguments after `--`.
const std::vector<std::string>& args();

// Training mode (--train): ces::training() and ces::set_training(), declared in ces/config.hpp.

} // namespace ces
