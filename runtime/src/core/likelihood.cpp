// The compiled half of multiply(x, f) (design in include/ces/likelihood.hpp): the normalisation
// in log space and the errors.
#include <ces/error.hpp>
#include <ces/likelihood.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ces::detail {

void throw_bad_likelihood(double value, std::size_t index, bool log_domain) {
  if (log_domain)
    throw error(fmt::format("multiply: the log likelihood of value {} is {} (it must be a number "
                            "below +inf; -inf means impossible)",
                            index, value));
  throw error(fmt::format("multiply: the likelihood of value {} is {} (it must be finite and >= 0)",
                          index, value));
}

void throw_impossible_reading() {
  throw error("multiply: the likelihood is 0 for every value: the reading is impossible under "
              "every value of the distribution");
}

double normalise_log_likelihoods(std::vector<double>& lw, const double* weights) {
  const std::size_t n = lw.size();
  if (weights)
    for (std::size_t i = 0; i < n; ++i) lw[i] += std::log(weights[i]);
  double m = -std::numeric_limits<double>::infinity();
  for (double v : lw) m = std::max(m, v);
  if (m == -std::numeric_limits<double>::infinity()) throw_impossible_reading();
  double sum = 0.0;
  for (double& v : lw) sum += (v = std::exp(v - m));
  const double inv = 1.0 / sum;
  for (double& v : lw) v *= inv;
  // x's weights are normalised (or uniform: 1/n each), so the evidence is the mean likelihood.
  return m + std::log(sum) - (weights ? 0.0 : std::log(static_cast<double>(n)));
}

} // namespace ces::detail
