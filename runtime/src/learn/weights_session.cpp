// The --weights session (weights_session.hpp): approximators load their entries when they are
// made and are kept alive so that the trained weights can be saved after the program's main.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/fa.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>

#include "weights_session.hpp"

namespace ces::detail {

std::vector<std::weak_ptr<fa_state>>& registry() {
  // Every approximator of the process, so that --weights saves them all at its end.
  static std::vector<std::weak_ptr<fa_state>> r;
  return r;
}

std::unique_ptr<weights_session>& session() {
  // --weights names one file for the whole process.
  static std::unique_ptr<weights_session> s;
  return s;
}

std::string stats_entry(const std::string& name) {
  return name + ":inputs";
}

// Registers the approximator and, under --weights, loads its entry.
void fa_core::attach() {
  registry().push_back(state_);
  if (auto& ws = session()) {
    ws->kept.push_back(state_);
    if (ws->store) {
      std::string kind;
      std::vector<std::size_t> shape;
      if (!ws->store->find(state_->name, kind, shape) || shape.empty())
        throw error(fmt::format("weight file '{}', approximator '{}': the file has no approximator "
                                "of this name (the program declares it); nothing was loaded",
                                ws->path, state_->name));
      // A Table 1 declaration takes its input size from the entry (the first shape entry: every
      // kind's shape starts with its input size, docs/learning.md).
      if (!in_dim_) in_dim_ = shape.front();
      ensure(in_dim_);
      ws->store->load_into(state_->name, *state_->model); // checks kind and shape
      if (state_->inputs) {
        // An entry without statistics holds weights trained on raw inputs, which frozen empty
        // statistics (mean 0, no scaling) reproduce.
        if (ws->store->find(stats_entry(state_->name), kind, shape))
          ws->store->load_into(stats_entry(state_->name), *state_->inputs);
        else
          state_->inputs = nullptr; // and the wrapper keeps mean 0, no scaling
      }
      return;
    }
  }
  if (in_dim_) ensure(in_dim_);
}

std::vector<named_approximator> live_approximators() {
  std::vector<named_approximator> out;
  auto& r = registry();
  r.erase(std::remove_if(r.begin(), r.end(), [](const auto& w) { return w.expired(); }), r.end());
  for (const auto& w : r) {
    auto s = w.lock();
    if (s->model) out.push_back({s->name, s->model.get()});
    if (s->model && s->inputs) out.push_back({stats_entry(s->name), s->inputs});
  }
  return out;
}

} // namespace ces::detail

namespace ces {

void use_weights_file(const std::string& path) {
  auto ws = std::make_unique<detail::weights_session>();
  ws->path = path;
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    ws->store = std::make_unique<weight_store>(path);
  } else if (!training()) {
    throw error(fmt::format("weight file '{}' does not exist (without --train the weights must "
                            "come from a file)",
                            path));
  }
  detail::session() = std::move(ws);
}

void finish_weights() {
  auto ws = std::move(detail::session());
  if (!ws) return;
  if (ws->store) {
    const auto left = ws->store->unclaimed();
    if (!left.empty())
      throw error(fmt::format("weight file '{}' has approximators the program did not create: {}; "
                              "nothing was saved",
                              ws->path, fmt::join(left, ", ")));
  }
  if (training()) save_weights(ws->path, detail::live_approximators());
}

} // namespace ces
