// Score propagation, back-propagation into the approximators and gradient application (design
// in learn.hpp).
#include <ces/error.hpp>
#include <ces/learn.hpp>
#include <ces/tracked.hpp>
#include <ces/training_losses.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace ces::detail {
namespace {

constexpr double score_decay = 0.8;
constexpr unsigned score_horizon = 16;
constexpr std::size_t max_parts = 24;

// Input row of table row t.
std::uint32_t input_row(const score_part& p, std::uint32_t t) {
  return p.table_row ? (*p.table_row)[t] : 0u;
}

// Keep at most max_parts, dropping the oldest first: the most Bayes updates carried, and among
// equally old parts the earliest evaluations, so that an approximator evaluated on an input that
// already carries max_parts parts of age 0 keeps its own, fresh part (and gets its gradient).
void bound_parts(sample_scores& s) {
  if (s.parts.size() <= max_parts) return;
  std::stable_sort(s.parts.begin(), s.parts.end(), [](const score_part& a, const score_part& b) {
    if (a.age != b.age) return a.age < b.age;
    return a.rec->serial > b.rec->serial;
  });
  s.parts.resize(max_parts);
}

std::map<std::string, train_record>& error_table() {
  // The run's .train() errors, reported at its end: one table per process.
  static std::map<std::string, train_record> t;
  return t;
}

// Approximators with a pending gradient (shared: a record may outlive its fa<>).
std::set<std::shared_ptr<fa_state>>& touched() {
  // The training step after a cycle applies every pending gradient of the process.
  static std::set<std::shared_ptr<fa_state>> t;
  return t;
}

// The approximator's pending gradient, sized to its parameters (zeros when it was not).
void size_pending(fa_state& st) {
  const std::size_t params = st.model->parameters().size();
  if (st.pending.size() != params) st.pending.assign(params, 0.0);
}

// Back-propagation: adds J(x)^T v, x the record's input row `row`, to the pending gradient of
// the record's approximator (sized by size_pending).
void backpropagate(const fa_record& rec, std::size_t row, const double* v) {
  fa_state& st = *rec.owner;
  st.model->backward(rec.inputs.data() + row * st.model->input_size(), v, st.pending.data());
}

// Sum of g_i * coefficients per input row of one part: the vectors to back-propagate.
std::map<std::uint32_t, std::vector<double>> per_input_row(const score_part& p,
                                                           const std::vector<double>& g) {
  std::vector<double> by_table(p.table->size() / p.k, 0.0);
  for (std::size_t i = 0; i < p.pick.size(); ++i) by_table[p.pick[i]] += g[i];
  std::map<std::uint32_t, std::vector<double>> rows;
  for (std::uint32_t t = 0; t < by_table.size(); ++t) {
    if (by_table[t] == 0.0) continue;
    auto& v = rows[input_row(p, t)];
    if (v.empty()) v.assign(p.k, 0.0);
    const double f = by_table[t] * p.scale;
    const double* c = p.table->data() + std::size_t(t) * p.k;
    for (std::size_t k = 0; k < p.k; ++k) v[k] += f * c[k];
  }
  return rows;
}

// A part whose every sample has its own coefficient row (built by mixing).
score_part dense_part(const score_part& like, std::size_t n, std::vector<double> coeff,
                      std::vector<std::uint32_t> rows, bool per_row) {
  score_part q;
  q.rec = like.rec;
  q.k = like.k;
  q.age = like.age;
  q.table = std::make_shared<const std::vector<double>>(std::move(coeff));
  if (per_row) q.table_row = std::make_shared<const std::vector<std::uint32_t>>(std::move(rows));
  q.pick.resize(n);
  for (std::size_t i = 0; i < n; ++i) q.pick[i] = static_cast<std::uint32_t>(i);
  return q;
}

} // namespace

bool want_scores() {
  return training();
}

std::uint64_t next_record_serial() {
  static std::uint64_t serial = 0;
  return ++serial;
}

scores_ptr gather_scores(const scores_ptr& s, const std::vector<std::uint32_t>& idx) {
  if (!s) return nullptr;
  auto out = std::make_shared<sample_scores>();
  out->n = idx.size();
  out->parts.reserve(s->parts.size());
  for (const score_part& p : s->parts) {
    score_part q;
    q.rec = p.rec;
    q.k = p.k;
    q.table = p.table;
    q.table_row = p.table_row;
    q.scale = p.scale;
    q.age = p.age;
    q.pick.resize(idx.size());
    for (std::size_t i = 0; i < idx.size(); ++i) q.pick[i] = p.pick[idx[i]];
    out->parts.push_back(std::move(q));
  }
  return out;
}

scores_ptr add_scores(const scores_ptr& a, const scores_ptr& b) {
  if (!a) return b;
  if (!b) return a;
  if (a->n != b->n) throw error("internal: adding scores of different sample counts");
  // Parts of one approximator stay side by side; their gradients add when train() combines them
  // (paper §3.4).
  auto out = std::make_shared<sample_scores>(*a);
  out->parts.insert(out->parts.end(), b->parts.begin(), b->parts.end());
  bound_parts(*out);
  return out;
}

scores_ptr merge_scores(const scores_ptr& s, const std::vector<std::uint32_t>& group,
                        const std::vector<double>& p, std::size_t merged) {
  if (!s) return nullptr;
  std::vector<double> total(merged, 0.0);
  for (std::size_t i = 0; i < group.size(); ++i)
    if (group[i] < merged) total[group[i]] += p[i];
  auto out = std::make_shared<sample_scores>();
  out->n = merged;
  for (const score_part& q : s->parts) {
    // A merged atom's score is the probability-weighted mean of its members'. Members that used
    // different input rows of a per-draw evaluation cannot share one coefficient row: such a
    // part is dropped (documented approximation; merging per-draw samples is rare).
    std::vector<std::uint32_t> rows(merged, UINT32_MAX);
    bool agree = true;
    for (std::size_t i = 0; i < group.size() && agree; ++i) {
      if (group[i] >= merged) continue;
      const std::uint32_t r = input_row(q, q.pick[i]);
      if (rows[group[i]] == UINT32_MAX) rows[group[i]] = r;
      agree = rows[group[i]] == r;
    }
    if (!agree) continue;
    for (auto& r : rows)
      if (r == UINT32_MAX) r = 0;
    std::vector<double> coeff(merged * q.k, 0.0);
    for (std::size_t i = 0; i < group.size(); ++i) {
      if (group[i] >= merged || total[group[i]] <= 0.0) continue;
      const double w = q.scale * p[i] / total[group[i]];
      const double* c = q.table->data() + std::size_t(q.pick[i]) * q.k;
      for (std::size_t k = 0; k < q.k; ++k) coeff[group[i] * q.k + k] += w * c[k];
    }
    out->parts.push_back(
        dense_part(q, merged, std::move(coeff), std::move(rows), q.table_row != nullptr));
  }
  return out;
}

scores_ptr decay_scores(const scores_ptr& s) {
  if (!s) return nullptr;
  auto out = std::make_shared<sample_scores>();
  out->n = s->n;
  for (const score_part& p : s->parts) {
    if (p.age + 1 > score_horizon) continue;
    score_part q = p;
    q.age = p.age + 1;
    q.scale *= score_decay;
    out->parts.push_back(std::move(q));
  }
  if (out->parts.empty()) return nullptr;
  return out;
}

scores_ptr add_weighted_scores(const scores_ptr& s, std::size_t n, const scores_ptr& t,
                               const std::vector<std::uint32_t>& cols, const std::vector<double>& r,
                               std::size_t per_row) {
  if (!t) return s;
  // Sample i takes the score of ONE of its neighbours, drawn with probability r_ij: an unbiased
  // estimate of the mixture sum_j r_ij t_j that keeps the scores factored (a gather of t's
  // shared tables, O(n) per part) instead of n x per_row x k dense coefficients per part, which
  // made a Bayes update with scores cost 100x its evaluation (docs/learning.md, "multiply").
  // The draw uses a counter-based hash, not the program's random engine, so training does not
  // move the program's random stream; one draw per sample, shared by all parts (the neighbour's
  // parts belong together).
  static std::uint64_t call = 0;
  ++call;
  std::vector<std::uint32_t> chosen(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t z = (call * 0x9E3779B97F4A7C15ull) ^ (std::uint64_t(i) * 0xBF58476D1CE4E5B9ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const double u = static_cast<double>(z >> 11) * 0x1.0p-53;
    const double* ri = r.data() + i * per_row;
    double total = 0.0;
    for (std::size_t j = 0; j < per_row; ++j) total += ri[j];
    std::size_t j = 0;
    double acc = ri[0];
    while (j + 1 < per_row && acc <= u * total) acc += ri[++j];
    chosen[i] = cols[i * per_row + j];
  }
  return add_scores(s, gather_scores(t, chosen));
}

void accumulate_gradient(const scores_ptr& s, const std::vector<double>& g) {
  if (!s) return;
  if (g.size() != s->n) throw error("internal: gradient weights and scores differ in size");
  for (const score_part& p : s->parts) {
    size_pending(*p.rec->owner);
    for (const auto& [row, v] : per_input_row(p, g)) backpropagate(*p.rec, row, v.data());
    touched().insert(p.rec->owner);
  }
}

void apply_pending_gradients() {
  for (const auto& st : touched()) {
    if (!st->opt)
      st->opt = std::make_unique<optimizer>(st->model->parameters().size(), st->learning_rate);
    st->opt->step(st->model->parameters(), st->pending);
    std::fill(st->pending.begin(), st->pending.end(), 0.0);
    attribute_training_loss(st->name);
  }
  touched().clear();
  end_training_step();
}

namespace {
train_observer& observer_slot() {
  // One listener per process: the robot layer, while there is a robot.
  static train_observer o = nullptr;
  return o;
}
} // namespace

void set_train_observer(train_observer observer) {
  observer_slot() = observer;
}

void report_train(const std::vector<double>& values, const std::vector<double>& weights,
                  double target, const char* label) {
  if (const train_observer o = observer_slot()) o(values, weights, target, label ? label : "");
}

void record_error(const std::string& label, double err) {
  auto& r = error_table()[label];
  r.label = label;
  ++r.count;
  r.sum_sq += err * err;
  r.sum_abs += std::abs(err);
  r.max_abs = std::max(r.max_abs, std::abs(err));
}

} // namespace ces::detail

namespace ces {

std::vector<train_record> recorded_errors() {
  std::vector<train_record> out;
  for (const auto& [label, r] : detail::error_table()) out.push_back(r);
  return out;
}

void clear_recorded_errors() {
  detail::error_table().clear();
}

} // namespace ces

// ---- tracked_double (tracked.hpp) ----

namespace ces::detail {

gradient_ptr combine_gradients(double a, const gradient_ptr& ga, double b, const gradient_ptr& gb) {
  if ((!ga || a == 0.0) && (!gb || b == 0.0)) return nullptr;
  auto out = std::make_shared<value_gradient>();
  auto add = [&](double f, const gradient_ptr& g) {
    if (!g || f == 0.0) return;
    for (const gradient_entry& e : g->entries) {
      auto same =
          std::find_if(out->entries.begin(), out->entries.end(),
                       [&](const gradient_entry& o) { return o.rec == e.rec && o.row == e.row; });
      if (same == out->entries.end()) {
        gradient_entry c = e;
        for (double& v : c.coeff) v *= f;
        out->entries.push_back(std::move(c));
      } else {
        for (std::size_t k = 0; k < e.coeff.size(); ++k) same->coeff[k] += f * e.coeff[k];
      }
    }
  };
  add(a, ga);
  add(b, gb);
  return out;
}

gradient_ptr expectation_gradient(const scores_ptr& s, const std::vector<double>& centred) {
  if (!s) return nullptr;
  auto out = std::make_shared<value_gradient>();
  for (const score_part& p : s->parts)
    for (auto& [row, v] : per_input_row(p, centred))
      out->entries.push_back({p.rec, row, std::move(v)});
  return out;
}

void train_tracked(double value, const gradient_ptr& g, double target, const char* label) {
  if (unknown_truth(target)) return;
  if (!std::isfinite(target))
    throw error(fmt::format("train(): the target {} is not finite", target));
  report_train({value}, {}, target, label);
  if (!training()) {
    record_error(label ? label : "unnamed", value - target);
    return;
  }
  if (!g) return;
  const double err = value - target; // d/dv of (v - t)^2 / 2
  note_training_loss(0.5 * err * err);
  for (const gradient_entry& e : g->entries) {
    size_pending(*e.rec->owner);
    std::vector<double> v(e.coeff.size());
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = err * e.coeff[k];
    backpropagate(*e.rec, e.row, v.data());
    touched().insert(e.rec->owner);
  }
  apply_pending_gradients();
}

} // namespace ces::detail
