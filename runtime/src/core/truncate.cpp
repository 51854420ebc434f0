// Sampled truncation for double and vector<double> (ces/multiply.hpp, prob<T>::truncate): the
// lowest-density eps of the mass dropped, the density a sample's own, its kernel density
// estimate's or its exact one, then resampled back to N.
#include <ces/engine.hpp>
#include <ces/multiply.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/density.hpp"

namespace ces::detail {

namespace {
// Drop the lowest-density eps of mass (lq: each sample's log density), then resample back to N.
// Samples are dropped in ascending order of density while the dropped mass stays within eps
// (never all of them); only the lowest ones need ordering, so a partial sort of a few more
// than eps * n of them (a selection, then a sort of those) replaces a full sort, widened in the
// rare case that is not enough.
template <class T>
void truncate_by_density(prob<T>& x, double eps, const std::vector<double>& lq) {
  const std::size_t n = x.size();
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = x.weight(i);
  std::vector<std::pair<double, std::uint32_t>> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = {lq[i], static_cast<std::uint32_t>(i)};
  std::size_t sorted = std::min(n, 2 * static_cast<std::size_t>(eps * static_cast<double>(n)) + 64);
  for (;;) {
    // Selection, then a sort of the selected (a partial_sort's heap cost more at N = 1000).
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(sorted), order.end());
    std::sort(order.begin(), order.begin() + std::ptrdiff_t(sorted));
    double dropped = 0.0;
    std::size_t r = 0;
    for (; r + 1 < n && r < sorted; ++r) {
      const std::size_t i = order[r].second;
      if (dropped + w[i] > eps) break;
      dropped += w[i];
    }
    if (r < sorted || sorted == n) {
      for (std::size_t j = 0; j < r; ++j) w[order[j].second] = 0.0;
      break;
    }
    sorted = std::min(n, 2 * sorted); // every ordered sample fitted: order more
  }
  const std::size_t count = sample_count();
  const auto idx = resample_indices(w.data(), n, count);
  std::vector<T> out;
  out.reserve(count);
  for (auto i : idx) out.push_back(x.values()[i]);
  x = prob<T>::from_checked_samples(std::move(out), {}, {}, gather_scores(x.scores(), idx));
}
} // namespace

void truncate_sampled(prob<double>& x, double eps) {
  std::vector<double> lq(x.size());
  if (!x.density() && !x.is_exact()) {
    const kde1d k(x.values().data(), x.weights_or_null(), x.size());
    k.log_density(x.values().data(), x.size(), lq.data());
  } else {
    const auto log_q = log_density_of(x);
    for (std::size_t i = 0; i < x.size(); ++i) lq[i] = log_q(x.values()[i]);
  }
  truncate_by_density(x, eps, lq);
}

void truncate_sampled(prob<std::vector<double>>& x, double eps) {
  const auto log_q = log_density_of(x);
  std::vector<double> lq(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) lq[i] = log_q(x.values()[i]);
  truncate_by_density(x, eps, lq);
}

} // namespace ces::detail
