// Private: the pieces of a v1 trace line (docs/trace-format.md) that every robot writing one
// shares (the simulator's trace_v1.cpp, the log robot's log_trace.cpp): numbers as JSON and the
// watched variables' summaries, the line's "probs" object.
#pragma once

#include <string>
#include <vector>

namespace ces::detail {

// A number as JSON (the shortest form that reads back to the same double); not finite: null.
void put_number(std::string& buf, double v);
void put_numbers(std::string& buf, const std::vector<double>& v);
// The "probs" object, {NAME: summary, ...}, of every variable ces::watch marked, summarised now.
void put_watched_probs(std::string& buf);

// A robot other than the capital names' ces::robot writes the run's --trace itself (ces-mcl's log
// robot): finish_run() then leaves the file alone instead of writing an empty trace.
void claim_trace();
bool trace_claimed();

} // namespace ces::detail
