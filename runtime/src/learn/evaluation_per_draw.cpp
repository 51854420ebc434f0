// fa<In, Out> of a prob<> input (design in fa.hpp): the approximator evaluated on each draw of
// the input (equal rows evaluated once), the output distributions mixed over the draws, with
// their score parts.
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

namespace {

// The draws of a prob<> input to evaluate: its samples as they are (with their weights), or, for
// an exact input of several atoms, a stratified set of N of them.
template <class P>
struct input_draws {
  std::vector<std::uint32_t> idx;
  std::vector<double> weights;
  input_draws(const P& in) {
    if (in.is_exact()) {
      idx = resample_indices(in.weights_or_null(), in.size(), sample_count());
    } else {
      idx.resize(in.size());
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
      weights = in.weights();
    }
  }
};

const double* row_data(const prob<std::vector<double>>& in, std::size_t i) {
  return in.values()[i].data();
}
std::size_t row_size(const prob<std::vector<double>>& in, std::size_t i) {
  return in.values()[i].size();
}
const double* row_data(const prob<double>& in, std::size_t i) {
  return &in.values()[i];
}
std::size_t row_size(const prob<double>&, std::size_t) {
  return 1;
}

// Softmax of each block of `bins` raw outputs.
void block_softmax(std::vector<double>& a, std::size_t bins) {
  for (std::size_t d = 0; d * bins < a.size(); ++d) {
    std::vector<double> block(a.begin() + std::ptrdiff_t(d * bins),
                              a.begin() + std::ptrdiff_t((d + 1) * bins));
    softmax(block);
    std::copy(block.begin(), block.end(), a.begin() + std::ptrdiff_t(d * bins));
  }
}

// A hash of an input row's bits (the key of the distinct rows of one evaluation).
std::uint64_t row_hash(const double* x, std::size_t n) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ n;
  for (std::size_t j = 0; j < n; ++j) {
    std::uint64_t w;
    std::memcpy(&w, x + j, sizeof w);
    h = (h ^ w) * 0xff51afd7ed558ccdULL;
    h ^= h >> 32;
  }
  return h;
}

// The softmax probabilities of one evaluation's distinct input rows. Outside training the model
// is a fixed function of its input (approximator::forward's contract), so rows with the same
// bits (draws of a prob<> built from a few cases, such as a scan rotated by a sampled index)
// share one forward pass and get exactly the probabilities each would get alone. In training
// every row moves the input statistics before it is evaluated (also at the first evaluation,
// which makes them), and each row is evaluated.
class row_probabilities {
public:
  // bins = 0: one softmax over all raw outputs; else one per block of `bins`.
  row_probabilities(bool share, std::size_t bins) : share_(share), bins_(bins) {}
  const std::vector<double>& of(fa_core& core, const double* x, std::size_t n, double weight) {
    if (!share_) return own_ = softmaxed(core.eval_plain(x, n, weight));
    const std::uint64_t h = row_hash(x, n);
    const auto [it, fresh] = index_.try_emplace(h, rows_.size());
    if (!fresh) {
      const entry& e = rows_[it->second];
      if (e.n == n && std::memcmp(e.x, x, n * sizeof(double)) == 0) return e.p;
      return own_ = softmaxed(core.eval_plain(x, n, weight)); // another row of the same hash
    }
    rows_.push_back({x, n, softmaxed(core.eval_plain(x, n, weight))});
    return rows_.back().p;
  }

private:
  struct entry {
    const double* x; // the input's own storage, alive for the evaluation
    std::size_t n;
    std::vector<double> p;
  };
  std::vector<double> softmaxed(std::vector<double> p) const {
    if (bins_ == 0)
      softmax(p);
    else
      block_softmax(p, bins_);
    return p;
  }
  bool share_;
  std::size_t bins_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  std::deque<entry> rows_; // stable references
  std::vector<double> own_;
};

// Per-draw evaluation shared by both outputs: classes drawn per input draw, their probabilities.
template <class P>
void per_draw(fa_core& core, const std::shared_ptr<fa_state>& state, const P& in,
              const input_draws<P>& d, std::vector<std::size_t>& cls, std::vector<double>& probs,
              std::shared_ptr<fa_record>& rec) {
  const std::size_t m = d.idx.size();
  const bool scored = want_scores();
  if (scored) rec = new_rows_record(state, m);
  cls.resize(m);
  row_probabilities rows(!training(), 0);
  for (std::size_t i = 0; i < m; ++i) {
    const double* x = row_data(in, d.idx[i]);
    const std::size_t n = row_size(in, d.idx[i]);
    const std::vector<double>& p = rows.of(core, x, n, 1.0 / static_cast<double>(m));
    cls[i] = draw_from(p);
    if (scored) {
      rec->inputs.insert(rec->inputs.end(), x, x + n);
      probs.insert(probs.end(), p.begin(), p.end());
    }
    if (i == 0) probs.reserve(scored ? m * p.size() : 0);
  }
}

template <class P>
scores_ptr per_draw_scores(const P& in, const input_draws<P>& d,
                           const std::shared_ptr<fa_record>& rec, std::size_t k,
                           const std::vector<std::size_t>& cls, const std::vector<double>& probs) {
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
prob<double> histogram_per_draw(fa_core& core, const std::shared_ptr<fa_state>& state,
                                const P& in) {
  const input_draws<P> d(in);
  std::vector<std::size_t> cls;
  std::vector<double> probs;
  std::shared_ptr<fa_record> rec;
  per_draw(core, state, in, d, cls, probs, rec);
  const double k = static_cast<double>(state->model->output_size());
  std::vector<double> v(cls.size());
  for (std::size_t i = 0; i < cls.size(); ++i)
    v[i] = (static_cast<double>(cls[i]) + uniform01()) / k;
  auto scores = per_draw_scores(in, d, rec, state->model->output_size(), cls, probs);
  return prob<double>::from_checked_samples(std::move(v), d.weights, {}, std::move(scores));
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
    auto rec = new_record(state_, in, n);
    // Table row (d, b): e_(d,b) - p_d on element d's block, 0 elsewhere; one part per element.
    auto table = std::make_shared<std::vector<double>>(raw * raw, 0.0);
    for (std::size_t d = 0; d < dims; ++d)
      for (std::size_t b = 0; b < bins; ++b)
        score_row(table->data() + (d * bins + b) * raw + d * bins, p.data() + d * bins, bins, b);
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
  if (scored) rec = new_rows_record(state, m);
  std::vector<std::vector<double>> v(m);
  std::size_t raw = 0;
  row_probabilities rows(!training(), bins);
  for (std::size_t i = 0; i < m; ++i) {
    const double* x = row_data(in, d.idx[i]);
    const std::size_t n = row_size(in, d.idx[i]);
    const std::vector<double>& p = rows.of(core, x, n, 1.0 / static_cast<double>(m));
    raw = p.size();
    const std::size_t dims = raw / bins;
    v[i].resize(dims);
    std::vector<double> c(raw);
    for (std::size_t e = 0; e < dims; ++e) {
      std::vector<double> block(p.begin() + std::ptrdiff_t(e * bins),
                                p.begin() + std::ptrdiff_t((e + 1) * bins));
      const std::size_t b = draw_from(block);
      v[i][e] = (static_cast<double>(b) + uniform01()) / static_cast<double>(bins);
      score_row(c.data() + e * bins, block.data(), bins, b);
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
  return prob<std::vector<double>>::from_checked_samples(std::move(v), d.weights, {},
                                                         std::move(scores));
}
} // namespace

prob<int> fa_core::eval_categorical(const prob<std::vector<double>>& in) {
  return categorical_per_draw(*this, state_, in);
}
prob<double> fa_core::eval_histogram(const prob<std::vector<double>>& in) {
  return histogram_per_draw(*this, state_, in);
}
prob<int> fa_core::eval_categorical(const prob<double>& in) {
  return categorical_per_draw(*this, state_, in);
}
prob<double> fa_core::eval_histogram(const prob<double>& in) {
  return histogram_per_draw(*this, state_, in);
}

} // namespace ces::detail
