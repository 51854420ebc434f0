// Private: the random engine's position and the runtime configuration as bytes, for the
// snapshots of a replayable run (runtime/src/shell/replay.cpp; defined in config.cpp, where the
// engine's state lives).
#pragma once

#include <string>
#include <string_view>

namespace ces::detail {

// Appends the engine's state (seed, stream position, the block being read, a spare normal) and
// config()'s fields.
void save_engine_state(std::string& out);
// Restores what save_engine_state wrote, consuming it (ces::error when `in` is too short).
void load_engine_state(std::string_view& in);

} // namespace ces::detail
