// x.train(target) for every value type (spec §5; design in learn.hpp).
//   * prob<double> (and other floating types): loss -log q_x(target), q_x the kernel density of
//     x's samples at the target. Responsibilities r_i of the samples for the target give the
//     gradient sum_i (w_i - r_i) s_i; they are computed in log space, so a target far from every
//     sample still pulls (towards the nearest samples).
//   * discrete values (int, bool, any T with ==): loss -log P(x == target); gradient
//     -sum_i w_i ([v_i == target] / P - 1) s_i. A target that no sample has gives no gradient.
// Outside training mode nothing is updated: the error of x against target is recorded under the
// label (|mean - target| for continuous values, 0/1 for the most probable value of discrete
// ones), which is what a robot program's report is computed from.
#pragma once

#include <ces/learn.hpp>
#include <ces/prob.hpp>
#include <ces/training_losses.hpp>

#include <cmath>

#include <concepts>
#include <type_traits>
#include <vector>

namespace ces::detail {

void train_continuous(const prob<double>& x, double target, const char* label);

template <class T>
void train_value(const prob<T>& x, const T& target, const char* label) {
  if constexpr (std::is_same_v<T, double>) {
    train_continuous(x, target, label);
  } else if constexpr (std::is_floating_point_v<T>) {
    train_continuous(prob<double>(x), static_cast<double>(target), label);
  } else {
    static_assert(std::equality_comparable<T>,
                  "train(): the value type needs == (or must be a floating-point type)");
    const std::size_t n = x.size();
    double pt = 0.0;
    std::size_t best = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (x.values()[i] == target) pt += x.weight(i);
      if (x.weight(i) > x.weight(best)) best = i;
    }
    if constexpr (std::is_convertible_v<T, double>) {
      std::vector<double> v(x.values().begin(), x.values().end());
      report_train(v, x.weights(), static_cast<double>(target), label);
    }
    if (!training()) {
      record_error(label ? label : "unnamed", x.values()[best] == target ? 0.0 : 1.0);
      return;
    }
    if (!x.scores() || !(pt > 0.0)) return;
    std::vector<double> g(n);
    for (std::size_t i = 0; i < n; ++i)
      g[i] = -x.weight(i) * ((x.values()[i] == target ? 1.0 / pt : 0.0) - 1.0);
    note_training_loss(-std::log(pt));
    accumulate_gradient(x.scores(), g);
    apply_pending_gradients();
  }
}

} // namespace ces::detail
