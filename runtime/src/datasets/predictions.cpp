// Saving a classifier's predictions (ces/datasets.hpp): checked whole, then written as one JSON
// object through the runtime's atomic write (atomic_file.hpp), so a scorer never reads half a file.
// Probabilities are written in the shortest form that reads back to the same double.
#include <ces/datasets.hpp>
#include <ces/error.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include <ces/atomic_file.hpp>

namespace ces::datasets {

void save_predictions(const std::string& path, const predictions& p) {
  const std::string doing = fmt::format("cannot save predictions to '{}'", path);
  const std::size_t k = p.classes.size();
  if (k == 0) throw error(doing + ": no classes");
  if (p.probabilities.size() != p.labels.size())
    throw error(fmt::format("{}: {} rows of probabilities for {} labels", doing,
                            p.probabilities.size(), p.labels.size()));
  for (std::size_t i = 0; i < p.labels.size(); ++i) {
    if (p.labels[i] < 0 || static_cast<std::size_t>(p.labels[i]) >= k)
      throw error(
          fmt::format("{}: row {} has label {}, not 0 to {}", doing, i, p.labels[i], k - 1));
    if (p.probabilities[i].size() != k)
      throw error(fmt::format("{}: row {} has {} probabilities for {} classes", doing, i,
                              p.probabilities[i].size(), k));
    for (double q : p.probabilities[i])
      if (!(q >= 0.0 && q <= 1.0))
        throw error(fmt::format("{}: row {} has probability {}, not in [0, 1]", doing, i, q));
  }
  if (!std::isfinite(p.train_s) || !std::isfinite(p.predict_us))
    throw error(doing + ": a time that is not finite");
  const nlohmann::json j = {{"classes", p.classes},
                            {"labels", p.labels},
                            {"probabilities", p.probabilities},
                            {"train_s", p.train_s},
                            {"predict_us", p.predict_us}};
  detail::atomic_write_file(path, doing, "predictions", j.dump() + "\n");
}

} // namespace ces::datasets
