// Private to the learn layer: what the approximator core (evaluation.cpp) and the per-draw
// evaluation (evaluation_per_draw.cpp) share: a softmax in place, a draw from a categorical
// distribution, the records of an evaluation and the score parts of categorical draws.
#pragma once

#include <ces/fa.hpp>
#include <ces/learn.hpp>

#include <cstddef>
#include <memory>
#include <vector>

namespace ces::detail {

// a[i] = exp(a[i] - max a) / their sum.
void softmax(std::vector<double>& a);

// A class drawn from the probabilities p with the runtime's engine (one uniform draw).
std::size_t draw_from(const std::vector<double>& p);

// The score row of a draw of class c from softmax probabilities p[0..k): e_c - p.
void score_row(double* row, const double* p, std::size_t k, std::size_t c);

// A record of this evaluation for the score parts, with its input rows.
std::shared_ptr<fa_record> new_record(const std::shared_ptr<fa_state>& owner, const double* in,
                                      std::size_t n);

// A record of a per-draw evaluation of `rows` input rows (appended as they are evaluated).
std::shared_ptr<fa_record> new_rows_record(const std::shared_ptr<fa_state>& owner,
                                           std::size_t rows);

// The score part of draws from a softmax: a draw of class c has coefficients e_c - p.
// Shared probabilities (one input): a table of one row per class, samples pick their class.
score_part classes_part(const std::shared_ptr<fa_record>& rec, const std::vector<double>& p,
                        const std::vector<std::size_t>& cls);

// Per-draw probabilities (one input row per draw): one table row per draw.
score_part per_draw_part(const std::shared_ptr<fa_record>& rec, std::size_t k,
                         const std::vector<std::size_t>& cls, const std::vector<double>& probs);

} // namespace ces::detail
