// The approximator core of fa<In, Out>: construction, shape inference and checks, and the
// output distributions of a plain input with their score parts (designs in fa.hpp, learn.hpp).
// A prob<> input is evaluated per draw (evaluation_per_draw.cpp), train() of a continuous
// value is train_continuous.cpp; input standardisation is in standardisation.hpp, the
// --weights session in weights_session.cpp.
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
#include "learn/evaluation_rows.hpp"
#include "standardisation.hpp"
#include "weights_session.hpp"

namespace ces::detail {

void softmax(std::vector<double>& a) {
  const double m = *std::max_element(a.begin(), a.end());
  double s = 0.0;
  for (double& v : a) s += (v = std::exp(v - m));
  for (double& v : a) v /= s;
}

std::size_t draw_from(const std::vector<double>& p) {
  double u = uniform01();
  for (std::size_t k = 0; k < p.size(); ++k) {
    u -= p[k];
    if (u < 0.0) return k;
  }
  return p.size() - 1;
}

// The score row of a draw of class c from softmax probabilities p[0..k): e_c - p.
void score_row(double* row, const double* p, std::size_t k, std::size_t c) {
  for (std::size_t j = 0; j < k; ++j) row[j] = (c == j ? 1.0 : 0.0) - p[j];
}

// A record of this evaluation for the score parts, with its input rows.
std::shared_ptr<fa_record> new_record(const std::shared_ptr<fa_state>& owner, const double* in,
                                      std::size_t n) {
  auto rec = std::make_shared<fa_record>();
  rec->owner = owner;
  rec->inputs.assign(in, in + n);
  return rec;
}

// A record of a per-draw evaluation of `rows` input rows (appended as they are evaluated).
std::shared_ptr<fa_record> new_rows_record(const std::shared_ptr<fa_state>& owner,
                                           std::size_t rows) {
  auto rec = std::make_shared<fa_record>();
  rec->owner = owner;
  rec->rows = rows;
  return rec;
}

// The score part of draws from a softmax: a draw of class c has coefficients e_c - p.
// Shared probabilities (one input): a table of one row per class, samples pick their class.
score_part classes_part(const std::shared_ptr<fa_record>& rec, const std::vector<double>& p,
                        const std::vector<std::size_t>& cls) {
  const std::size_t k = p.size();
  auto table = std::make_shared<std::vector<double>>(k * k);
  for (std::size_t c = 0; c < k; ++c) score_row(table->data() + c * k, p.data(), k, c);
  score_part part;
  part.rec = rec;
  part.k = k;
  part.table = std::move(table);
  part.pick.assign(cls.begin(), cls.end());
  return part;
}
// Per-draw probabilities (one input row per draw): one table row per draw.
score_part per_draw_part(const std::shared_ptr<fa_record>& rec, std::size_t k,
                         const std::vector<std::size_t>& cls, const std::vector<double>& probs) {
  const std::size_t n = cls.size();
  auto table = std::make_shared<std::vector<double>>(n * k);
  auto rows = std::make_shared<std::vector<std::uint32_t>>(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*rows)[i] = static_cast<std::uint32_t>(i);
    score_row(table->data() + i * k, probs.data() + i * k, k, cls[i]);
  }
  score_part part;
  part.rec = rec;
  part.k = k;
  part.table = std::move(table);
  part.table_row = std::move(rows);
  part.pick.resize(n);
  for (std::size_t i = 0; i < n; ++i) part.pick[i] = static_cast<std::uint32_t>(i);
  return part;
}

namespace {

std::size_t structure_count(approximator_kind kind) {
  return kind == approximator_kind::twoLayerNeuronet ? 1 : 0;
}
const char* kind_name(approximator_kind kind) {
  return kind == approximator_kind::twoLayerNeuronet ? "twoLayerNeuronet" : "linear";
}

// A fresh approximator's record, starting at the configured step size.
std::shared_ptr<fa_state> new_state() {
  auto st = std::make_shared<fa_state>();
  st->learning_rate = config().learning_rate;
  return st;
}

} // namespace

fa_core::fa_core(const char* name, output out, approximator_kind kind,
                 std::vector<std::size_t> args)
    : state_(new_state()), out_(out), kind_(kind) {
  state_->name = name ? name : fmt::format("fa{}", registry().size());
  const std::size_t sc = structure_count(kind);
  if (args.size() == sc) {
    structure_ = args;
  } else if (args.size() == sc + 2) {
    in_dim_ = args[0];
    out_dim_ = args[1];
    structure_.assign(args.begin() + 2, args.end());
    if (in_dim_ == 0 || out_dim_ == 0)
      throw error(fmt::format("fa '{}': input and output sizes must be positive, not {} and {}",
                              state_->name, in_dim_, out_dim_));
  } else {
    throw error(fmt::format("fa '{}': {} takes {} or {} numbers (in, out{}), not {}", state_->name,
                            kind_name(kind), sc, sc + 2, sc ? ", hidden" : "", args.size()));
  }
  check_dims();
  attach();
}

fa_core::fa_core(const char* name, output out, approximator_factory make, std::size_t in,
                 std::size_t out_dim)
    : state_(new_state()), out_(out), factory_(std::move(make)) {
  state_->name = name ? name : fmt::format("fa{}", registry().size());
  if (!factory_)
    throw error(fmt::format("fa '{}': the approximator factory is empty", state_->name));
  if ((in == 0) != (out_dim == 0))
    throw error(fmt::format("fa '{}': input and output sizes must both be given (positive) or "
                            "both be left to inference, not {} and {}",
                            state_->name, in, out_dim));
  in_dim_ = in;
  out_dim_ = out_dim;
  check_dims();
  attach();
}

fa_core::fa_core(const char* name, output out, std::unique_ptr<approximator> model)
    : state_(new_state()), out_(out) {
  state_->name = name ? name : fmt::format("fa{}", registry().size());
  if (!model) throw error(fmt::format("fa '{}': the approximator is null", state_->name));
  const std::size_t raw = model->output_size();
  in_dim_ = model->input_size();
  if (out_ == output::histogram && raw != fa_histogram_bins)
    throw error(fmt::format("fa '{}': a prob<double> output needs {} raw outputs (one per "
                            "histogram bin), the approximator has {}",
                            state_->name, fa_histogram_bins, raw));
  if (out_ == output::histograms && (raw == 0 || raw % fa_histogram_bins != 0))
    throw error(fmt::format("fa '{}': a prob<vector<double>> output needs {} raw outputs per "
                            "element, the approximator has {}",
                            state_->name, fa_histogram_bins, raw));
  out_dim_ = out_ == output::histogram    ? 1
             : out_ == output::histograms ? raw / fa_histogram_bins
                                          : raw;
  check_dims();
  check_user_model(model.get(), in_dim_, raw);
  state_->model = std::move(model);
  attach();
}

void fa_core::check_dims() {
  if (out_ == output::histogram && out_dim_ > 1)
    throw error(fmt::format("fa '{}': a prob<double> output is one-dimensional (out = 1, not {})",
                            state_->name, out_dim_));
  if (out_ == output::categorical && out_dim_ == 1)
    throw error(fmt::format("fa '{}': a prob<int> output needs at least 2 classes", state_->name));
  if (out_dim_ == 0) out_dim_ = out_ == output::categorical ? 2 : 1;
}

std::size_t fa_core::raw_outputs() const {
  return out_ == output::histogram    ? fa_histogram_bins
         : out_ == output::histograms ? fa_histogram_bins * out_dim_
                                      : out_dim_;
}

void fa_core::check_user_model(const approximator* m, std::size_t in, std::size_t raw) const {
  if (!m) throw error(fmt::format("fa '{}': the approximator factory returned null", state_->name));
  const std::string kind = m->kind();
  if (kind.empty())
    throw error(fmt::format("fa '{}': the approximator's kind() is empty (weight files and "
                            "messages need a name)",
                            state_->name));
  if (m->input_size() != in || m->output_size() != raw)
    throw error(fmt::format("fa '{}': the {} approximator has {} inputs and {} raw outputs, but "
                            "{} and {} are needed",
                            state_->name, kind, m->input_size(), m->output_size(), in, raw));
}

fa_core::~fa_core() = default;

const std::string& fa_core::name() const {
  return state_->name;
}

void fa_core::set_learning_rate(double r) {
  if (!(std::isfinite(r) && r > 0.0))
    throw error(
        fmt::format("fa '{}': learning rate {} must be a finite number > 0", state_->name, r));
  state_->learning_rate = r;
  if (state_->opt) state_->opt->set_learning_rate(r);
}

void fa_core::ensure(std::size_t in) {
  if (state_->model) {
    if (in != in_dim_)
      throw error(
          fmt::format("fa '{}': input of size {}, but it takes {}", state_->name, in, in_dim_));
    return;
  }
  in_dim_ = in;
  if (in == 0) throw error(fmt::format("fa '{}': an input of size 0", state_->name));
  const std::size_t raw = raw_outputs();
  if (factory_) {
    auto m = factory_(in, raw);
    check_user_model(m.get(), in, raw);
    state_->model = std::move(m);
    return;
  }
  // Initial parameters depend on the program's seed and the approximator's name only, so adding
  // an approximator does not change the others, nor the program's random stream.
  // The basis is not FNV's standard one; initial parameters, and so trained weights, depend on it.
  constexpr std::uint64_t basis = 1469598103934665603ull;
  const std::uint64_t h =
      fnv1a64_bytes(basis ^ current_seed(), state_->name.data(), state_->name.size());
  auto kind = make_approximator(kind_, in, raw, structure_, h);
  if (!config().standardize_inputs) {
    state_->model = std::move(kind);
    return;
  }
  auto model = std::make_unique<standardised>(std::move(kind));
  state_->inputs = &model->stats();
  state_->model = std::move(model);
}

std::vector<double> fa_core::eval_plain(const double* in, std::size_t n, double observe_weight) {
  ensure(n);
  observe_inputs(*state_, in, observe_weight);
  std::vector<double> out(state_->model->output_size());
  state_->model->forward(in, out.data());
  return out;
}

prob<int> fa_core::eval_categorical(const double* in, std::size_t n) {
  std::vector<double> p = eval_plain(in, n);
  softmax(p);
  const std::size_t k = p.size();
  std::vector<int> v(k);
  for (std::size_t c = 0; c < k; ++c) v[c] = static_cast<int>(c);
  scores_ptr scores;
  if (want_scores()) {
    auto rec = new_record(state_, in, n);
    std::vector<std::size_t> cls(k);
    for (std::size_t c = 0; c < k; ++c) cls[c] = c;
    auto s = std::make_shared<sample_scores>();
    s->n = k;
    s->parts.push_back(classes_part(rec, p, cls));
    scores = s;
  }
  return prob<int>::from_weighted_atoms(std::move(v), p, std::move(scores));
}

prob<double> fa_core::eval_histogram(const double* in, std::size_t n) {
  std::vector<double> p = eval_plain(in, n);
  softmax(p);
  const std::size_t k = p.size();
  const std::size_t count = sample_count();
  // Stratified over the bins, uniform within a bin.
  const auto bins = resample_indices(p.data(), k, count);
  std::vector<double> v(count);
  std::vector<std::size_t> cls(count);
  for (std::size_t i = 0; i < count; ++i) {
    cls[i] = bins[i];
    v[i] = (static_cast<double>(bins[i]) + uniform01()) / static_cast<double>(k);
  }
  scores_ptr scores;
  if (want_scores()) {
    auto rec = new_record(state_, in, n);
    auto s = std::make_shared<sample_scores>();
    s->n = count;
    s->parts.push_back(classes_part(rec, p, cls));
    scores = s;
  }
  return prob<double>::from_checked_samples(std::move(v), {}, {}, std::move(scores));
}

} // namespace ces::detail
