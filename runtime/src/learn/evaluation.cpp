// fa<In, Out>'s compiled part: shape inference and checks, output distributions with their
// scores, and train() for continuous values (designs in fa.hpp, learn.hpp, train.hpp).
#include <ces/config.hpp>
#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/fa.hpp>
#include <ces/train.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>

#include <algorithm>
#include <cmath>
#include <limits>

#include "density.hpp"

namespace ces::detail {
namespace {

std::vector<std::weak_ptr<fa_state>>& registry() {
  static std::vector<std::weak_ptr<fa_state>> r;
  return r;
}

// The --weights session: the file's path, its entries when it existed, and the approximators
// kept alive for saving (a program's approximators die with its main before the save).
struct weights_session {
  std::string path;
  std::unique_ptr<weight_store> store;
  std::vector<std::shared_ptr<fa_state>> kept;
};
std::unique_ptr<weights_session>& session() {
  static std::unique_ptr<weights_session> s;
  return s;
}

std::size_t structure_count(approximator_kind kind) {
  return kind == approximator_kind::twoLayerNeuronet ? 1 : 0;
}
const char* kind_name(approximator_kind kind) {
  return kind == approximator_kind::twoLayerNeuronet ? "twoLayerNeuronet" : "linear";
}

void softmax(std::vector<double>& a) {
  const double m = *std::max_element(a.begin(), a.end());
  double s = 0.0;
  for (double& v : a) s += (v = std::exp(v - m));
  for (double& v : a) v /= s;
}

// ---- input standardisation ----
// A robot program hands its nets raw sensor units (sonar in cm, pixels in [0, 1] on a varying
// background), and online training on them with tanh units stalls: large common-mode inputs
// saturate the units or drown the signal. Shipped kinds therefore see each input standardised,
// (x - mean) / sd, with running statistics over every evaluation in training mode (each
// evaluation weighs 1 in total, spread over its rows, so a per-draw evaluation counts once);
// outside training mode they stay as trained. Running means settle (the k-th evaluation moves
// them by 1/k), so the function the net learns stops shifting early in a long training run. The
// statistics are an approximator-shaped record (kind "inputStandardizer", shape {I}, values
// [mean (I), M2 (I), total weight]) so that weight files store and check them like any entry.

class input_stats final : public approximator {
public:
  explicit input_stats(std::size_t in) : in_(in), p_(2 * in + 1, 0.0) {}
  std::string kind() const override { return "inputStandardizer"; }
  std::size_t input_size() const override { return in_; }
  std::size_t output_size() const override { return in_; }
  std::vector<std::size_t> shape() const override { return {in_}; }
  std::span<double> parameters() override { return p_; }
  std::span<const double> parameters() const override { return p_; }
  void forward(const double* in, double* out) const override {
    const double* mean = p_.data();
    const double* m2 = p_.data() + in_;
    const double w = p_[2 * in_];
    for (std::size_t i = 0; i < in_; ++i) {
      const double sd = w > 0.0 ? std::sqrt(m2[i] / w) : 0.0;
      out[i] = sd > 1e-9 ? (in[i] - mean[i]) / sd : in[i] - mean[i];
    }
  }
  void backward(const double*, const double*, double*) const override {} // not trained
  // Weighted Welford update with one input row of weight w.
  void observe(const double* x, double w) {
    double* mean = p_.data();
    double* m2 = p_.data() + in_;
    double& total = p_[2 * in_];
    total += w;
    const double f = w / total;
    for (std::size_t i = 0; i < in_; ++i) {
      const double d = x[i] - mean[i];
      mean[i] += f * d;
      m2[i] += w * d * (x[i] - mean[i]);
    }
  }

private:
  std::size_t in_;
  std::vector<double> p_;
};

// A shipped kind behind its input statistics: the same kind, shape and parameters (weight files
// see the kind itself), evaluated and differentiated at the standardised input.
class standardised final : public approximator {
public:
  standardised(std::unique_ptr<approximator> inner)
      : inner_(std::move(inner)), stats_(inner_->input_size()), buf_(inner_->input_size()) {}
  std::string kind() const override { return inner_->kind(); }
  std::size_t input_size() const override { return inner_->input_size(); }
  std::size_t output_size() const override { return inner_->output_size(); }
  std::vector<std::size_t> shape() const override { return inner_->shape(); }
  std::span<double> parameters() override { return inner_->parameters(); }
  std::span<const double> parameters() const override { return inner_->parameters(); }
  void forward(const double* in, double* out) const override {
    stats_.forward(in, buf_.data());
    inner_->forward(buf_.data(), out);
  }
  void backward(const double* in, const double* v, double* grad) const override {
    stats_.forward(in, buf_.data());
    inner_->backward(buf_.data(), v, grad);
  }
  input_stats& stats() { return stats_; }

private:
  std::unique_ptr<approximator> inner_;
  input_stats stats_;
  mutable std::vector<double> buf_;
};

// Training mode: the statistics learn from this evaluation's input rows.
void observe_inputs(fa_state& st, const double* x, double weight) {
  if (st.inputs && training()) static_cast<input_stats*>(st.inputs)->observe(x, weight);
}

std::string stats_entry(const std::string& name) { return name + ":inputs"; }

std::size_t draw_from(const std::vector<double>& p) {
  double u = uniform01();
  for (std::size_t k = 0; k < p.size(); ++k) {
    u -= p[k];
    if (u < 0.0) return k;
  }
  return p.size() - 1;
}

// The score part of draws from a softmax: a draw of class c has coefficients e_c - p.
// Shared probabilities (one input): a table of one row per class, samples pick their class.
score_part classes_part(const std::shared_ptr<fa_record>& rec, const std::vector<double>& p,
                        const std::vector<std::size_t>& cls) {
  const std::size_t k = p.size();
  auto table = std::make_shared<std::vector<double>>(k * k);
  for (std::size_t c = 0; c < k; ++c)
    for (std::size_t j = 0; j < k; ++j) (*table)[c * k + j] = (c == j ? 1.0 : 0.0) - p[j];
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
    for (std::size_t j = 0; j < k; ++j) (*table)[i * k + j] = (cls[i] == j ? 1.0 : 0.0) - probs[i * k + j];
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

// A fresh approximator's record, starting at the configured step size.
std::shared_ptr<fa_state> new_state() {
  auto st = std::make_shared<fa_state>();
  st->learning_rate = config().learning_rate;
  return st;
}

} // namespace

fa_core::fa_core(const char* name, output out, approximator_kind kind, std::vector<std::size_t> args)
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
  if (!factory_) throw error(fmt::format("fa '{}': the approximator factory is empty", state_->name));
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
  out_dim_ = out_ == output::histogram ? 1 : out_ == output::histograms ? raw / fa_histogram_bins : raw;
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
        // A file written before inputs were standardised has no statistics: its weights were
        // trained on raw inputs, which frozen empty statistics (mean 0, no scaling) reproduce.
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

const std::string& fa_core::name() const { return state_->name; }

void fa_core::set_learning_rate(double r) {
  if (!(std::isfinite(r) && r > 0.0))
    throw error(fmt::format("fa '{}': learning rate {} must be a finite number > 0", state_->name, r));
  state_->learning_rate = r;
  if (state_->opt) state_->opt->set_learning_rate(r);
}

void fa_core::ensure(std::size_t in) {
  if (state_->model) {
    if (in != in_dim_)
      throw error(fmt::format("fa '{}': input of size {}, but it takes {}", state_->name, in, in_dim_));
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
  unsigned long long h = 1469598103934665603ull ^ current_seed();
  for (char c : state_->name) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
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
    auto rec = std::make_shared<fa_record>();
    rec->owner = state_;
    rec->inputs.assign(in, in + n);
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
    auto rec = std::make_shared<fa_record>();
    rec->owner = state_;
    rec->inputs.assign(in, in + n);
    auto s = std::make_shared<sample_scores>();
    s->n = count;
    s->parts.push_back(classes_part(rec, p, cls));
    scores = s;
  }
  return prob<double>::from_checked_samples(std::move(v), {}, {}, std::move(scores));
}

namespace {

// The draws of a prob<> input to evaluate: its samples as they are (with their weights), or, for
// an exact input of several atoms, a stratified set of N of them.
template <class P>
struct input_draws {
  std::vector<std::uint32_t> idx;
  std::vector<double> weights;
  input_draws(const P& in) {
    if (in.is_exact()) {
      idx = resample_indices(in.weights().empty() ? nullptr : in.weights().data(), in.size(),
                             sample_count());
    } else {
      idx.resize(in.size());
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
      weights = in.weights();
    }
  }
};

const double* row_data(const prob<std::vector<double>>& in, std::size_t i) { return in.values()[i].data(); }
std::size_t row_size(const prob<std::vector<double>>& in, std::size_t i) { return in.values()[i].size(); }
const double* row_data(const prob<double>& in, std::size_t i) { return &in.values()[i]; }
std::size_t row_size(const prob<double>&, std::size_t) { return 1; }

// Per-draw evaluation shared by both outputs: classes drawn per input draw, their probabilities.
template <class P>
void per_draw(fa_core& core, const std::shared_ptr<fa_state>& state, const P& in,
              const input_draws<P>& d, std::vector<std::size_t>& cls, std::vector<double>& probs,
              std::shared_ptr<fa_record>& rec) {
  const std::size_t m = d.idx.size();
  const bool scored = want_scores();
  if (scored) {
    rec = std::make_shared<fa_record>();
    rec->owner = state;
    rec->rows = m;
  }
  cls.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const double* x = row_data(in, d.idx[i]);
    const std::size_t n = row_size(in, d.idx[i]);
    std::vector<double> p = core.eval_plain(x, n, 1.0 / static_cast<double>(m));
    softmax(p);
    cls[i] = draw_from(p);
    if (scored) {
      rec->inputs.insert(rec->inputs.end(), x, x + n);
      probs.insert(probs.end(), p.begin(), p.end());
    }
    if (i == 0) probs.reserve(scored ? m * p.size() : 0);
  }
}

template <class P>
scores_ptr per_draw_scores(const P& in, const input_draws<P>& d, const std::shared_ptr<fa_record>& rec,
                           std::size_t k, const std::vector<std::size_t>& cls,
                           const std::vector<double>& probs) {
  if (!rec) return gather_scores(in.scores(), d.idx);
  auto s = std::make_shared<sample_scores>();
  s->n = cls.size();
  s->parts.push_back(per_draw_part(rec, k, cls, probs));
  return add_scores(gather_scores(in.scores(), d.idx), s);
}

template <class P>
prob<int> categorical_per_draw(fa_core& core, const std::shared_ptr<fa_state>& state, const P& in) {
  const input_draws<P> d(in);
  std::vector<std::size_t> cls;
  std::vector<double> probs;
  std::shared_ptr<fa_record> rec;
  per_draw(core, state, in, d, cls, probs, rec);
  std::vector<int> v(cls.begin(), cls.end());
  auto scores = per_draw_scores(in, d, rec, state->model->output_size(), cls, probs);
  return prob<int>::from_checked_samples(std::move(v), d.weights, {}, std::move(scores));
}

template <class P>
prob<double> histogram_per_draw(fa_core& core, const std::shared_ptr<fa_state>& state, const P& in) {
  const input_draws<P> d(in);
  std::vector<std::size_t> cls;
  std::vector<double> probs;
  std::shared_ptr<fa_record> rec;
  per_draw(core, state, in, d, cls, probs, rec);
  const double k = static_cast<double>(state->model->output_size());
  std::vector<double> v(cls.size());
  for (std::size_t i = 0; i < cls.size(); ++i) v[i] = (static_cast<double>(cls[i]) + uniform01()) / k;
  auto scores = per_draw_scores(in, d, rec, state->model->output_size(), cls, probs);
  return prob<double>::from_checked_samples(std::move(v), d.weights, {}, std::move(scores));
}

} // namespace

namespace {
// Softmax of each block of `bins` raw outputs.
void block_softmax(std::vector<double>& a, std::size_t bins) {
  for (std::size_t d = 0; d * bins < a.size(); ++d) {
    std::vector<double> block(a.begin() + std::ptrdiff_t(d * bins), a.begin() + std::ptrdiff_t((d + 1) * bins));
    softmax(block);
    std::copy(block.begin(), block.end(), a.begin() + std::ptrdiff_t(d * bins));
  }
}
} // namespace

prob<std::vector<double>> fa_core::eval_histograms(const double* in, std::size_t n) {
  std::vector<double> p = eval_plain(in, n);
  const std::size_t bins = fa_histogram_bins, dims = p.size() / bins, raw = p.size();
  block_softmax(p, bins);
  const std::size_t count = sample_count();
  std::vector<std::vector<double>> v(count, std::vector<double>(dims));
  std::vector<std::vector<std::uint32_t>> picks(dims);
  for (std::size_t d = 0; d < dims; ++d) {
    const auto b = resample_indices(p.data() + d * bins, bins, count); // stratified per element
    picks[d].resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      v[i][d] = (static_cast<double>(b[i]) + uniform01()) / static_cast<double>(bins);
      picks[d][i] = static_cast<std::uint32_t>(d * bins + b[i]);
    }
  }
  scores_ptr scores;
  if (want_scores()) {
    auto rec = std::make_shared<fa_record>();
    rec->owner = state_;
    rec->inputs.assign(in, in + n);
    // Table row (d, b): e_(d,b) - p_d on element d's block, 0 elsewhere; one part per element.
    auto table = std::make_shared<std::vector<double>>(raw * raw, 0.0);
    for (std::size_t d = 0; d < dims; ++d)
      for (std::size_t b = 0; b < bins; ++b)
        for (std::size_t j = 0; j < bins; ++j)
          (*table)[(d * bins + b) * raw + d * bins + j] = (b == j ? 1.0 : 0.0) - p[d * bins + j];
    auto s = std::make_shared<sample_scores>();
    s->n = count;
    for (std::size_t d = 0; d < dims; ++d) {
      score_part part;
      part.rec = rec;
      part.k = raw;
      part.table = table;
      part.pick = std::move(picks[d]);
      s->parts.push_back(std::move(part));
    }
    scores = s;
  }
  return prob<std::vector<double>>::from_checked_samples(std::move(v), {}, {}, std::move(scores));
}

namespace {
template <class P>
prob<std::vector<double>> histograms_per_draw(fa_core& core, const std::shared_ptr<fa_state>& state,
                                              const P& in);
} // namespace

prob<std::vector<double>> fa_core::eval_histograms(const prob<std::vector<double>>& in) {
  return histograms_per_draw(*this, state_, in);
}
prob<std::vector<double>> fa_core::eval_histograms(const prob<double>& in) {
  return histograms_per_draw(*this, state_, in);
}

namespace {
template <class P>
prob<std::vector<double>> histograms_per_draw(fa_core& core, const std::shared_ptr<fa_state>& state,
                                              const P& in) {
  const input_draws<P> d(in);
  const std::size_t m = d.idx.size();
  const bool scored = want_scores();
  const std::size_t bins = fa_histogram_bins;
  std::shared_ptr<fa_record> rec;
  std::vector<double> coeff;
  if (scored) {
    rec = std::make_shared<fa_record>();
    rec->owner = state;
    rec->rows = m;
  }
  std::vector<std::vector<double>> v(m);
  std::size_t raw = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double* x = row_data(in, d.idx[i]);
    const std::size_t n = row_size(in, d.idx[i]);
    std::vector<double> p = core.eval_plain(x, n, 1.0 / static_cast<double>(m));
    raw = p.size();
    block_softmax(p, bins);
    const std::size_t dims = raw / bins;
    v[i].resize(dims);
    std::vector<double> c(raw);
    for (std::size_t e = 0; e < dims; ++e) {
      std::vector<double> block(p.begin() + std::ptrdiff_t(e * bins), p.begin() + std::ptrdiff_t((e + 1) * bins));
      const std::size_t b = draw_from(block);
      v[i][e] = (static_cast<double>(b) + uniform01()) / static_cast<double>(bins);
      for (std::size_t j = 0; j < bins; ++j) c[e * bins + j] = (b == j ? 1.0 : 0.0) - block[j];
    }
    if (scored) {
      rec->inputs.insert(rec->inputs.end(), x, x + n);
      coeff.insert(coeff.end(), c.begin(), c.end());
    }
  }
  scores_ptr own;
  if (scored) {
    score_part part;
    part.rec = rec;
    part.k = raw;
    part.table = std::make_shared<const std::vector<double>>(std::move(coeff));
    auto rows = std::make_shared<std::vector<std::uint32_t>>(m);
    part.pick.resize(m);
    for (std::size_t i = 0; i < m; ++i) (*rows)[i] = part.pick[i] = static_cast<std::uint32_t>(i);
    part.table_row = std::move(rows);
    auto s = std::make_shared<sample_scores>();
    s->n = m;
    s->parts.push_back(std::move(part));
    own = s;
  }
  auto scores = add_scores(gather_scores(in.scores(), d.idx), own);
  return prob<std::vector<double>>::from_checked_samples(std::move(v), d.weights, {}, std::move(scores));
}
} // namespace

prob<int> fa_core::eval_categorical(const prob<std::vector<double>>& in) {
  return categorical_per_draw(*this, state_, in);
}
prob<double> fa_core::eval_histogram(const prob<std::vector<double>>& in) {
  return histogram_per_draw(*this, state_, in);
}
prob<int> fa_core::eval_categorical(const prob<double>& in) { return categorical_per_draw(*this, state_, in); }
prob<double> fa_core::eval_histogram(const prob<double>& in) { return histogram_per_draw(*this, state_, in); }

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

void train_continuous(const prob<double>& x, double target, const char* label) {
  if (!std::isfinite(target)) throw error(fmt::format("train(): the target {} is not finite", target));
  report_train(x.values(), x.weights(), target, label);
  if (!training()) {
    record_error(label ? label : "unnamed", x.expectation() - target);
    return;
  }
  if (!x.scores() || x.size() < 2) return;
  const std::size_t n = x.size();
  const kde1d k(x.values().data(), x.weights().empty() ? nullptr : x.weights().data(), n);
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
  accumulate_gradient(x.scores(), g);
  apply_pending_gradients();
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
