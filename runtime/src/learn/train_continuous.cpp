// train() of a continuous value (design in train.hpp): the loss of the value's distribution at
// the target, its gradient through the value's scores, and the error recorded outside
// training mode.
#include <ces/config.hpp>
#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/fa.hpp>
#include <ces/train.hpp>
#include <ces/training_losses.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "core/density.hpp"
#include "kernels/fnv1a.hpp"
#include "standardisation.hpp"
#include "weights_session.hpp"

namespace ces::detail {

void train_continuous(const prob<double>& x, double target, const char* label) {
  if (unknown_truth(target)) return;
  if (!std::isfinite(target))
    throw error(fmt::format("train(): the target {} is not finite", target));
  report_train(x.values(), x.weights(), target, label);
  if (!training()) {
    record_error(label ? label : "unnamed", x.expectation() - target);
    return;
  }
  if (!x.scores() || x.size() < 2) return;
  const std::size_t n = x.size();
  const kde1d k(x.values().data(), x.weights_or_null(), n);
  const double h = k.bandwidth();
  std::vector<double> r(n);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double z = (target - x.values()[i]) / h;
    r[i] = std::log(x.weight(i)) - 0.5 * z * z;
    top = std::max(top, r[i]);
  }
  double sum = 0.0;
  for (double& v : r) sum += (v = std::exp(v - top));
  std::vector<double> g(n);
  for (std::size_t i = 0; i < n; ++i) g[i] = x.weight(i) - r[i] / sum;
  // -log q(target), q the kernel density (Gaussian kernel, bandwidth h): for the trace only.
  note_training_loss(std::log(h) + 0.5 * std::log(2 * std::numbers::pi) - top - std::log(sum));
  accumulate_gradient(x.scores(), g);
  apply_pending_gradients();
}

} // namespace ces::detail
