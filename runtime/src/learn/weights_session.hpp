// The --weights session and the registry of live approximators (private to runtime/src/learn):
// which approximators a program has made, and the weight file they load from and save to.
#pragma once

#include <ces/approximator.hpp>
#include <ces/learn.hpp>

#include <memory>
#include <string>
#include <vector>

namespace ces::detail {

// The --weights session: the file's path, its entries when it existed, and the approximators
// kept alive for saving (a program's approximators die with its main before the save).
struct weights_session {
  std::string path;
  std::unique_ptr<weight_store> store;
  std::vector<std::shared_ptr<fa_state>> kept;
};
// The session in force (null without --weights).
std::unique_ptr<weights_session>& session();

// Every approximator made so far, in order of construction (expired ones are skipped).
std::vector<std::weak_ptr<fa_state>>& registry();

// The weight-file entry of an approximator's input statistics.
std::string stats_entry(const std::string& name);

} // namespace ces::detail
