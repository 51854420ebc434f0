// The distribution library (paper §2.1, spec §1): capital names as in the paper, lower-case
// aliases beside them. Parameters are checked; bad ones throw ces::error naming the function,
// the parameter and its value.
//
// Discrete distributions with a small support are exact (BERNOULLI, CATEGORICAL, UNIFORMINT and
// BINOMIAL while their support fits the exact limit); the others are config().samples i.i.d.
// samples that remember their log density (log mass for POISSON) for multiply().
// A normal with variance 0 is the exact point mass at its mean: Table 1 builds
// NORMAL1D(0, 0.1 * fabs(rotation)), which is variance 0 whenever the robot did not turn.
#pragma once

#include <ces/prob.hpp>

#include <vector>

namespace ces {

prob<double> UNIFORM1D(double a, double b);                // uniform on [a, b), b > a
prob<double> NORMAL1D(double mean, double variance);       // second argument is the VARIANCE
prob<int> BERNOULLI(double p);                             // exact {{0, 1-p}, {1, p}}
prob<int> UNIFORMINT(int a, int b);                        // uniform on {a, ..., b}, b >= a
prob<double> EXPONENTIAL(double rate);                     // rate > 0
prob<double> GAMMA(double shape, double scale);            // shape > 0, scale > 0
prob<double> BETA(double a, double b);                     // a > 0, b > 0
prob<int> POISSON(double mean);                            // mean >= 0
prob<int> BINOMIAL(int n, double p);                       // n >= 0, p in [0, 1]
prob<int> CATEGORICAL(const std::vector<double>& weights); // exact over 0..k-1, weights >= 0
prob<std::vector<double>> NORMALND(const std::vector<double>& mean,
                                   const std::vector<std::vector<double>>& covariance);

inline prob<double> uniform1d(double a, double b) {
  return UNIFORM1D(a, b);
}
inline prob<double> normal1d(double mean, double variance) {
  return NORMAL1D(mean, variance);
}
inline prob<int> bernoulli(double p) {
  return BERNOULLI(p);
}
inline prob<int> uniformint(int a, int b) {
  return UNIFORMINT(a, b);
}
inline prob<double> exponential(double rate) {
  return EXPONENTIAL(rate);
}
inline prob<double> gamma(double shape, double scale) {
  return GAMMA(shape, scale);
}
inline prob<double> beta(double a, double b) {
  return BETA(a, b);
}
inline prob<int> poisson(double mean) {
  return POISSON(mean);
}
inline prob<int> binomial(int n, double p) {
  return BINOMIAL(n, p);
}
inline prob<int> categorical(const std::vector<double>& weights) {
  return CATEGORICAL(weights);
}
inline prob<std::vector<double>> normalnd(const std::vector<double>& mean,
                                          const std::vector<std::vector<double>>& covariance) {
  return NORMALND(mean, covariance);
}

} // namespace ces
