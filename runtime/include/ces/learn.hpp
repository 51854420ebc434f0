// Gradient bookkeeping for learning through program code (paper §3, spec §5).
//
// Design overview
// ---------------
// A value carries, per sample (or exact atom) i, its *score*: the gradient of the log
// probability of the random choices that put sample i where it is, with respect to the
// parameters of every approximator that influenced it (docs/learning.md). Scores
// pass through code that is not differentiable — branches, integer maths — which is the paper's
// §3.3 point.
//
// Scores are kept factored, never as N x P numbers: an approximator evaluation records the
// inputs it saw (fa_record); a score_part gives each sample K coefficients on that record's raw
// outputs (an index into a shared table of coefficient rows) and the input row it used. The
// score of sample i is
//     s_i = sum over parts of J(input_row(i))^T coeff_i,
// J the Jacobian of the raw outputs (logits) with respect to the parameters. Operations move
// scores along the same index maps as the samples (gather, add); nothing touches J until
// train() asks for a gradient, and then only as vector-Jacobian products (one backward pass per
// recorded input row), so a train step costs O(N K + rows P), not O(N P).
//
// Bounded in endless loops: every multiply() (one filter cycle in a Bayes-filter loop) decays
// the scores it carries forward by score_decay (0.8), and parts that have gone through more than
// score_horizon (16) such updates, or are beyond the 24 most recent parts of a value, are
// dropped — an eligibility trace. Without training mode no scores are made at all, so plain
// runs pay nothing.
#pragma once

#include <ces/approximator.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ces {

// Training mode (spec §5): set by --train or set_training(). Defined with the program wrapper.
bool training();
void set_training(bool on);

namespace detail {

// One approximator with its optimiser and name; shared by fa<> and every record it made.
struct fa_state {
  std::string name;
  std::unique_ptr<approximator> model;
  // Shipped kinds see their inputs standardised (docs/learning.md, "Input standardisation"):
  // `model` is then a wrapper around the kind, and `inputs` its statistics (saved in weight
  // files as the entry "<name>:inputs"); null for a user's kind.
  approximator* inputs = nullptr;
  std::unique_ptr<optimizer> opt;
  std::vector<double> pending; // gradient accumulated during one train() call
  double learning_rate = 1e-3; // config().learning_rate when the fa is made
};

// Evaluation order: each record gets the next number, so that when a value carries more parts
// than it may keep, the newest evaluation's stays (see bound_parts in src/learn/scores.cpp).
std::uint64_t next_record_serial();

// The inputs one evaluation of an approximator saw (rows x input_size, row-major).
struct fa_record {
  std::uint64_t serial = next_record_serial();
  std::shared_ptr<fa_state> owner;
  std::size_t rows = 1;
  std::vector<double> inputs;
};

// One approximator evaluation's share of a value's scores, stored as a table of coefficient
// rows that samples point into: operations that move samples (gather, resample, type-I pairing)
// move only the `pick` indices, and a Bayes update's decay only changes `scale`, so carrying a
// part costs O(n), not O(n k). Sample i's coefficients are scale * table[pick[i]], applied at
// the input row table_row[pick[i]] of the record (row 0 when table_row is null).
struct score_part {
  std::shared_ptr<const fa_record> rec;
  std::size_t k = 0;                                           // coefficients per row
  std::shared_ptr<const std::vector<double>> table;            // rows x k
  std::shared_ptr<const std::vector<std::uint32_t>> table_row; // rows (or null)
  std::vector<std::uint32_t> pick;                             // n entries
  double scale = 1.0;
  unsigned age = 0; // Bayes updates carried through
};

struct sample_scores {
  std::size_t n = 0;
  std::vector<score_part> parts;
};
using scores_ptr = std::shared_ptr<const sample_scores>;

// ---- propagation primitives (src/learn/scores.cpp) ----
// Result sample k took source sample idx[k].
scores_ptr gather_scores(const scores_ptr& s, const std::vector<std::uint32_t>& idx);
// Row-aligned sum of two score sets over the same n samples (either may be null).
scores_ptr add_scores(const scores_ptr& a, const scores_ptr& b);
// Exact atoms merged: group[i] is the merged atom of atom i, p[i] its probability; a merged
// atom's score is the probability-weighted mean of its members' scores.
scores_ptr merge_scores(const scores_ptr& s, const std::vector<std::uint32_t>& group,
                        const std::vector<double>& p, std::size_t merged);
// One Bayes update later: every part's coefficients times the decay, one update older; parts
// past the horizon are dropped.
scores_ptr decay_scores(const scores_ptr& s);
// s_i + t_{j_i}: add to each of the n samples of s the score of one of another value's samples,
// j_i drawn with the responsibilities (an unbiased estimate of sum_j r_ij t_j that stays
// factored); per_row entries per sample: column cols[i * per_row + j] with responsibility
// r[i * per_row + j].
scores_ptr add_weighted_scores(const scores_ptr& s, std::size_t n, const scores_ptr& t,
                               const std::vector<std::uint32_t>& cols, const std::vector<double>& r,
                               std::size_t per_row);

// ---- train ----
// Adds sum_i g_i (s_i) to every approximator's pending gradient (g has n entries).
void accumulate_gradient(const scores_ptr& s, const std::vector<double>& g);
// Applies and clears every pending gradient (one optimiser step per approximator touched).
void apply_pending_gradients();
// Outside training mode: record |error| of a value against its target under a label.
void record_error(const std::string& label, double error);
// A NaN target outside training mode is a truth the robot does not know (a real robot has no
// teacher: GETTARGET gives NaN, docs/ros.md): train() then records nothing. In training mode a
// target that is not finite is an error.
inline bool unknown_truth(double target) {
  return std::isnan(target) && !training();
}

bool want_scores(); // training mode on: operations should carry scores

// Hands a trained value and its target to the train observer (the robot layer's
// ces::record_train while a robot is installed; nobody otherwise): values and weights (empty:
// equal) of the value's atoms or samples, in both modes.
void report_train(const std::vector<double>& values, const std::vector<double>& weights,
                  double target, const char* label);

// Who hears report_train. The robot layer installs itself with its robot (ces::set_robot):
// learning sits below the robot and does not include it. nullptr: nobody.
using train_observer = void (*)(std::span<const double> values, std::span<const double> weights,
                                double target, std::string_view label);
void set_train_observer(train_observer observer);

} // namespace detail

// Errors recorded by .train() outside training mode (spec §5), per target label.
struct train_record {
  std::string label;
  std::size_t count = 0;
  double sum_sq = 0.0, sum_abs = 0.0, max_abs = 0.0;
};
std::vector<train_record> recorded_errors();
void clear_recorded_errors();

} // namespace ces
