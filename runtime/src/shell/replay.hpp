// Private: how the program wrapper (program.cpp) sets up a recording or a replay (ces/replay.hpp
// has the design, docs/debugging.md the user's side).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ces::detail {

struct replay_settings {
  std::string record_dir;        // --snapshots DIR: record (empty: no)
  std::int64_t every = 600;      // --snapshot-every N cycles
  std::string replay_dir;        // --replay DIR (empty: from the program's start)
  std::string stop_at;           // --stop-at CYCLE|TIMEs (empty: no stop)
  std::string program;           // the run's identity, checked by a replay
  std::vector<std::string> args; // the program's own arguments (after --)
  std::string weights_path;      // --weights
  double time_limit = 0;         // --time
};

// The flags' combination, or an error message for the command line (empty: fine).
std::string check_replay_flags(const replay_settings& s, bool training);
// Before the program runs: clears the directory of a recording, or reads a replay's snapshots
// and digests and picks its snapshot (ces::error for a bad directory or file).
void start_replay(const replay_settings& s);
// After the program's run (also when it failed): writes a recording's digests; a replay that
// did not reach its stop is a ces::error.
void finish_replay(bool program_failed);

} // namespace ces::detail
