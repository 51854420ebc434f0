// prob<T>: a probability distribution over values of T, usable like a number.
//
// Design overview
// ---------------
// A prob<T> is a weighted set of values in one of two states (spec §1):
//   * exact   — a finite list of atoms {value, probability}; equal values are merged, and the
//               atoms are sorted when T is ordered. Point masses, enumerations and small
//               discrete library distributions are exact, and so is every result computed from
//               exact operands while its support fits config().effective_exact_limit().
//   * sampled — N weighted samples. The weights vector is empty when all weights are equal,
//               which is the common case and keeps the hot loops free of weight arithmetic.
// Invariant of the sampled state: the order of the samples carries no information (they are
// exchangeable). Library draws are i.i.d.; resampling shuffles its output. The type-I and
// problock engines rely on this to pair operands by a random cyclic offset instead of a full
// random permutation (see ops.hpp).
//
// Every operation in the runtime is built from five primitives, each of which maps result
// samples to the source samples they came from: draw (library), map (unary), combine (type-I
// and problock: result k is made from source samples idx_j(k), its weight the product),
// reweight (multiply: new log weights) and resample (index selection). Gradient bookkeeping for
// learning (spec §5) follows exactly these index maps.
//
// A continuous library distribution remembers its log density (detail::log_density) so that
// multiply() can use it exactly; any operation that changes the values drops it.
//
// A prob<double> may also hold the parametric (Gaussian) form of the sampled state (gaussian.hpp,
// docs/language.md "Parametric form"): exact mean and variance plus the recipe of the N samples
// it stands for, which values() computes on first use (bit-identical to the samples the eager
// operations would have drawn). Every observer below sees a sampled prob of N equal-weight
// samples; mean and variance are exact. A prob<vector<double>> may hold the multivariate form
// the same way (gaussian_nd.hpp: mean vector and covariance).
#pragma once

#include <ces/config.hpp>
#include <ces/error.hpp>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <numeric>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ces {

template <class T>
class prob;

template <class T>
struct is_prob : std::false_type {};
template <class T>
struct is_prob<prob<T>> : std::true_type {};
template <class T>
inline constexpr bool is_prob_v = is_prob<std::remove_cvref_t<T>>::value;

// base_t<X>: the plain type a problock body sees for a header variable of type X.
template <class T>
struct base_type {
  using type = T;
};
template <class T>
struct base_type<prob<T>> {
  using type = T;
};
template <class T>
using base_t = typename base_type<std::remove_cvref_t<T>>::type;

namespace detail {

// Log density (continuous T) or log mass (discrete T) of a library distribution.
template <class T>
struct log_density {
  virtual ~log_density() = default;
  virtual double operator()(const T& v) const = 0;
  // out[i] = log density at v[i]; kinds override it with a loop the compiler can inline.
  virtual void evaluate(const T* v, std::size_t n, double* out) const {
    for (std::size_t i = 0; i < n; ++i) out[i] = (*this)(v[i]);
  }
};
template <class T>
using density_ptr = std::shared_ptr<const log_density<T>>;

template <class T>
bool is_nan_value(const T& v) {
  if constexpr (std::is_floating_point_v<T>)
    return std::isnan(v);
  else
    return false;
}
template <class T>
bool is_finite_value(const T& v) {
  if constexpr (std::is_floating_point_v<T>)
    return std::isfinite(v);
  else
    return true;
}

// Compiled helpers (prob.cpp): each throws ces::error with a message quoting the offending value.
void check_enumeration_entry(double p, std::size_t index);
void check_enumeration_sum(double sum);
[[noreturn]] void throw_nan_value(const char* where);
[[noreturn]] void throw_empty(const char* where);
[[noreturn]] void throw_nan_result();
void check_weights(const std::vector<double>& w, std::size_t n, const char* where);

// Merge equal values of an atom list, drop zero-probability atoms, sort when T is ordered.
// group (optional) receives, for every input atom, the index of its merged atom (or
// UINT32_MAX when it was dropped for zero probability): scores follow the merge.
template <class T>
void merge_atoms(std::vector<T>& values, std::vector<double>& probs,
                 std::vector<std::uint32_t>* group = nullptr) {
  const std::size_t n = values.size();
  if (group) {
    group->resize(n);
    std::iota(group->begin(), group->end(), std::uint32_t{0});
  }
  if (n <= 1) return;
  if constexpr (std::totally_ordered<T>) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
    std::vector<T> v;
    std::vector<double> p;
    v.reserve(n);
    p.reserve(n);
    for (std::size_t i : order) {
      if (!v.empty() && v.back() == values[i])
        p.back() += probs[i];
      else {
        v.push_back(values[i]);
        p.push_back(probs[i]);
      }
      if (group) (*group)[i] = static_cast<std::uint32_t>(v.size() - 1);
    }
    values = std::move(v);
    probs = std::move(p);
  } else if constexpr (std::equality_comparable<T>) {
    std::vector<T> v;
    std::vector<double> p;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t j = 0;
      while (j < v.size() && !(v[j] == values[i])) ++j;
      if (j < v.size())
        p[j] += probs[i];
      else {
        v.push_back(values[i]);
        p.push_back(probs[i]);
      }
      if (group) (*group)[i] = static_cast<std::uint32_t>(j);
    }
    values = std::move(v);
    probs = std::move(p);
  }
  // Types without == keep their atoms as they are: equal values cannot be recognised.
  std::size_t keep = 0;
  std::vector<std::uint32_t> moved(values.size(), UINT32_MAX);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (probs[i] > 0.0 || (keep == 0 && i + 1 == values.size())) {
      if (keep != i) {
        values[keep] = std::move(values[i]);
        probs[keep] = probs[i];
      }
      moved[i] = static_cast<std::uint32_t>(keep);
      ++keep;
    }
  }
  values.resize(keep);
  probs.resize(keep);
  if (group)
    for (auto& g : *group) g = moved[g];
}

struct sample_scores;
using scores_ptr = std::shared_ptr<const sample_scores>;
scores_ptr merge_scores(const scores_ptr& s, const std::vector<std::uint32_t>& group,
                        const std::vector<double>& p, std::size_t merged);
scores_ptr gather_scores(const scores_ptr& s, const std::vector<std::uint32_t>& idx);

template <class T>
void train_value(const prob<T>& x, const T& target, const char* label);

template <class T>
struct prob_access;

template <class T>
void truncate_sampled(prob<T>& x, double eps);
void truncate_sampled(prob<double>& x, double eps);
void truncate_sampled(prob<std::vector<double>>& x, double eps);
void check_truncation_eps(double eps);

// The Gaussian form of a prob<double> (defined in runtime/src/core/gaussian.cpp).
struct gaussian;
void gaussian_retain(const gaussian& g) noexcept;  // one more reference (atomic)
void gaussian_release(const gaussian& g) noexcept; // one reference less; the last frees the node
// A counted reference to an immutable Gaussian node (an intrusive count, one allocation a node):
// copies share the node and may be read and destroyed on several threads.
class gaussian_ptr {
public:
  gaussian_ptr() noexcept = default;
  explicit gaussian_ptr(const gaussian* adopted) noexcept : g_(adopted) {} // takes one reference
  gaussian_ptr(const gaussian_ptr& o) noexcept : g_(o.g_) {
    if (g_) gaussian_retain(*g_);
  }
  gaussian_ptr(gaussian_ptr&& o) noexcept : g_(o.g_) { o.g_ = nullptr; }
  gaussian_ptr& operator=(gaussian_ptr o) noexcept {
    std::swap(g_, o.g_);
    return *this;
  }
  ~gaussian_ptr() {
    if (g_) gaussian_release(*g_);
  }
  void reset() noexcept { gaussian_ptr().swap(*this); }
  void swap(gaussian_ptr& o) noexcept { std::swap(g_, o.g_); }
  const gaussian* get() const noexcept { return g_; }
  const gaussian& operator*() const noexcept { return *g_; }
  const gaussian* operator->() const noexcept { return g_; }
  explicit operator bool() const noexcept { return g_ != nullptr; }
  bool operator==(std::nullptr_t) const noexcept { return g_ == nullptr; }

private:
  const gaussian* g_ = nullptr;
};
// The log density of N(mean, variance) for a node that keeps one (NORMAL1D's, multiply's), made on
// first use; an empty pointer for the others (a map drops the density, as on samples).
const density_ptr<double>& gaussian_density(const gaussian& g);
const std::vector<double>& gaussian_values(const gaussian& g); // the N samples, computed once
std::size_t gaussian_size(const gaussian& g);
double gaussian_mean(const gaussian& g);
// A Gaussian form restored from a snapshot (replay.hpp): its parameters and its N samples as the
// recorded run had them, so that closed forms and samples both continue bit for bit.
prob<double> gaussian_restored(double mean, double variance, std::vector<double> samples);
double gaussian_variance(const gaussian& g);

// The Gaussian-mixture form of a prob<double> (gaussian_mixture.hpp, core/gaussian_mixture.cpp).
struct gaussian_mixture;
using mixture_ptr = std::shared_ptr<const gaussian_mixture>;
const std::vector<double>& mixture_values(const gaussian_mixture& g); // N samples, drawn once
std::size_t mixture_size(const gaussian_mixture& g);
double mixture_mean(const gaussian_mixture& g);
// The Gaussian form of a prob<vector<double>> (gaussian_nd.hpp, core/gaussian_nd.cpp).
struct gaussian_nd;
using gaussian_nd_ptr = std::shared_ptr<const gaussian_nd>;
const std::vector<std::vector<double>>& gaussian_nd_values(const gaussian_nd& g);
std::size_t gaussian_nd_size(const gaussian_nd& g);
std::vector<double> gaussian_nd_mean(const gaussian_nd& g);

// The node type of a prob<T>'s Gaussian form (null for every T without one).
template <class T>
struct gaussian_node {
  using type = gaussian_ptr;
};
template <>
struct gaussian_node<std::vector<double>> {
  using type = gaussian_nd_ptr;
};
template <class T>
using gaussian_node_t = typename gaussian_node<T>::type;
template <class T>
inline constexpr bool has_gaussian_form_v =
    std::is_same_v<T, double> || std::is_same_v<T, std::vector<double>>;

} // namespace detail

template <class T>
class prob {
  static_assert(!is_prob<T>::value, "prob<prob<T>> is not supported: use prob<T>");
  static_assert(std::is_copy_constructible_v<T>, "prob<T> needs a copyable T");

public:
  using value_type = T;
  using atom = std::pair<T, double>;

  // The point mass at T{} (0 for numbers).
  prob() requires std::default_initializable<T> : values_(1) {}

  // Point mass: `x = 3;` (paper §2.1, type conversion).
  prob(const T& v) : values_{v} {
    if (!detail::is_finite_value(v)) detail::throw_nan_value("a point mass");
  }
  prob(T&& v) : values_{} {
    if (!detail::is_finite_value(v)) detail::throw_nan_value("a point mass");
    values_.push_back(std::move(v));
  }

  // A constructor's arguments construct one T: prob<std::vector<double>> v(2) is the point
  // mass at a vector of two zeros.
  template <class A0, class... A>
  requires(std::constructible_from<T, A0, A...> &&
           (sizeof...(A) > 0 ||
            (!std::is_convertible_v<A0, T> && !is_prob_v<A0>))) explicit prob(A0&& a0, A&&... a)
      : values_{} {
    values_.emplace_back(std::forward<A0>(a0), std::forward<A>(a)...);
  }

  // Enumeration: prob<int> x = {{1, 0.5}, {2, 0.5}};
  prob(std::initializer_list<atom> atoms) { assign_atoms(atoms.begin(), atoms.end()); }
  explicit prob(const std::vector<atom>& atoms) { assign_atoms(atoms.begin(), atoms.end()); }

  // prob<int> -> prob<double> and similar value conversions, atom by atom.
  template <class U>
  requires(!std::same_as<U, T> && std::convertible_to<const U&, T>) prob(const prob<U>& other)
      : weights_(other.weights()), exact_(other.is_exact()) {
    values_.reserve(other.size());
    for (const U& u : other.values()) values_.push_back(static_cast<T>(u));
    if (exact_ && values_.size() > 1) {
      auto v = std::move(values_);
      auto p = std::move(weights_);
      adopt_atoms(std::move(v), std::move(p), 1.0, other.scores());
    } else {
      scores_ = other.scores();
    }
  }

  // ---- construction from raw data (used by the library, the engines and tools) ----

  // Exact atoms; equal values are merged. The probabilities are checked like an enumeration's.
  static prob from_atoms(std::vector<T> values, std::vector<double> probs) {
    prob r(raw_tag{});
    if (values.empty()) detail::throw_empty("an exact distribution");
    if (values.size() != probs.size()) detail::check_weights(probs, values.size(), "atoms");
    double sum = 0.0;
    for (std::size_t i = 0; i < probs.size(); ++i) {
      detail::check_enumeration_entry(probs[i], i);
      sum += probs[i];
    }
    detail::check_enumeration_sum(sum);
    r.adopt_atoms(std::move(values), std::move(probs), sum);
    return r;
  }

  // Exact atoms whose probabilities are known to be valid but perhaps not normalised
  // (engine results: products of probabilities). Normalises only beyond rounding.
  static prob from_weighted_atoms(std::vector<T> values, std::vector<double> weights,
                                  detail::scores_ptr scores = {}) {
    prob r(raw_tag{});
    double sum = 0.0;
    for (double w : weights) sum += w;
    if (values.empty() || !(sum > 0.0)) detail::throw_empty("an exact result");
    if constexpr (std::is_floating_point_v<T>)
      for (const T& v : values)
        if (std::isnan(v)) detail::throw_nan_result();
    r.adopt_atoms(std::move(values), std::move(weights), sum, std::move(scores));
    return r;
  }

  // N weighted samples (weights empty: all equal). The values are checked for NaN.
  static prob from_samples(std::vector<T> values, std::vector<double> weights = {},
                           detail::density_ptr<T> density = {}) {
    if constexpr (std::is_floating_point_v<T>)
      for (const T& v : values)
        if (std::isnan(v)) detail::throw_nan_value("a sample");
    return from_checked_samples(std::move(values), std::move(weights), std::move(density));
  }

  // The same for values the caller has already checked for NaN (the engines check inside
  // their loops, where it costs nothing).
  static prob from_checked_samples(std::vector<T> values, std::vector<double> weights = {},
                                   detail::density_ptr<T> density = {},
                                   detail::scores_ptr scores = {}) {
    if (values.empty()) detail::throw_empty("a sampled distribution");
    detail::check_weights(weights, values.size(), "samples");
    return from_valid_samples(std::move(values), std::move(weights), std::move(density),
                              std::move(scores));
  }

  // The same for weights the caller has computed as one finite value >= 0 per sample (multiply's
  // normalised weights), which check_weights would only read once more.
  static prob from_valid_samples(std::vector<T> values, std::vector<double> weights = {},
                                 detail::density_ptr<T> density = {},
                                 detail::scores_ptr scores = {}) {
    prob r(raw_tag{});
    if (values.empty()) detail::throw_empty("a sampled distribution");
    if constexpr (std::equality_comparable<T>) {
      // All samples equal: the point mass, exactly (`y = x; y = y - x;` in a problock).
      const T& first = values.front();
      if (std::all_of(values.begin() + 1, values.end(), [&](const T& v) { return v == first; })) {
        // A point mass has probability 1 whatever the parameters: its score is 0, so the
        // samples' scores are dropped (merging them would cost n x parts x k for nothing; the
        // robot's `probTransl * cos(theta)` is this point mass whenever it stands still).
        (void)scores;
        r.values_.assign(1, first);
        return r;
      }
    }
    r.values_ = std::move(values);
    r.weights_ = std::move(weights);
    r.exact_ = false;
    r.density_ = std::move(density);
    r.scores_ = std::move(scores);
    return r;
  }

  // A Gaussian (gaussian.hpp): sampled, its N samples computed when values() is first called.
  // Its density, if it keeps one, is the node's (gaussian_density).
  static prob from_gaussian(detail::gaussian_ptr g) requires std::same_as<T, double> {
    prob r(raw_tag{});
    r.exact_ = false;
    r.gauss_ = std::move(g);
    return r;
  }
  // A vector Gaussian (gaussian_nd.hpp): likewise; its density, if it keeps one, comes with it.
  static prob
  from_gaussian(detail::gaussian_nd_ptr g,
                detail::density_ptr<T> density = {}) requires std::same_as<T, std::vector<double>> {
    prob r(raw_tag{});
    r.exact_ = false;
    r.gauss_ = std::move(g);
    r.density_ = std::move(density);
    return r;
  }
  // A Gaussian mixture (gaussian_mixture.hpp): sampled, its N samples drawn when first read.
  static prob from_mixture(detail::mixture_ptr g,
                           detail::density_ptr<T> density = {}) requires std::same_as<T, double> {
    prob r(raw_tag{});
    r.exact_ = false;
    r.mix_ = std::move(g);
    r.density_ = std::move(density);
    return r;
  }

  // ---- observation ----
  bool is_exact() const { return exact_; }
  std::size_t size() const {
    if constexpr (std::same_as<T, double>)
      if (gauss_) return detail::gaussian_size(*gauss_);
    if constexpr (std::same_as<T, double>)
      if (mix_) return detail::mixture_size(*mix_);
    if constexpr (std::same_as<T, std::vector<double>>)
      if (gauss_) return detail::gaussian_nd_size(*gauss_);
    return values_.size();
  }
  const std::vector<T>& values() const {
    if constexpr (std::same_as<T, double>)
      if (gauss_) return detail::gaussian_values(*gauss_);
    if constexpr (std::same_as<T, double>)
      if (mix_) return detail::mixture_values(*mix_);
    if constexpr (std::same_as<T, std::vector<double>>)
      if (gauss_) return detail::gaussian_nd_values(*gauss_);
    return values_;
  }
  // The Gaussian form (null unless this is one; see gaussian.hpp, gaussian_nd.hpp).
  const detail::gaussian_node_t<T>& gaussian_form() const { return gauss_; }
  // The Gaussian-mixture form (null unless this is one; see gaussian_mixture.hpp).
  const detail::mixture_ptr& mixture_form() const { return mix_; }
  // Probabilities (exact) or normalised weights (sampled); empty when all are equal.
  const std::vector<double>& weights() const { return weights_; }
  // The weights as the sample loops take them: nullptr when all are equal.
  const double* weights_or_null() const { return weights_.empty() ? nullptr : weights_.data(); }
  double weight(std::size_t i) const {
    return weights_.empty() ? 1.0 / static_cast<double>(size()) : weights_[i];
  }
  const detail::density_ptr<T>& density() const {
    if constexpr (std::same_as<T, double>)
      if (gauss_) return detail::gaussian_density(*gauss_);
    return density_;
  }
  // Per-sample scores for learning (learn.hpp); null unless an approximator influenced this.
  const detail::scores_ptr& scores() const { return scores_; }
  void set_scores(detail::scores_ptr s) { scores_ = std::move(s); }

  // x.train(target): "x should have been target here" (spec §5). In training mode every
  // approximator that influenced x takes one gradient step on the negative log-likelihood of
  // target under x; otherwise the error of x against target is recorded under `label`
  // (cesc passes the target's name; by default the call site).
  void train(const std::type_identity_t<T>& target, const char* label = nullptr) const {
    detail::train_value(*this, target, label);
  }

  // ---- back to plain values (spec §1): the expectation, computed in double ----
  template <class U>
  requires(std::is_arithmetic_v<U> && !std::same_as<U, bool> && std::is_arithmetic_v<T> &&
           !std::same_as<T, bool>)
  operator U() const {
    return static_cast<U>(expectation());
  }
  // prob<bool> converts only explicitly (double(cond) is P(cond)); never to bool, so that
  // `if (cond)` on a probabilistic condition cannot silently decide.
  template <class U>
  requires(std::is_arithmetic_v<U> && !std::same_as<U, bool> && std::same_as<T, bool>) explicit
  operator U() const {
    return static_cast<U>(expectation());
  }
  // prob<std::vector<double>> converts to the elementwise mean.
  operator std::vector<double>() const requires std::same_as<T, std::vector<double>> {
    return expectation_vector();
  }

  double expectation() const requires std::is_arithmetic_v<T> {
    if constexpr (std::same_as<T, double>)
      if (gauss_) return detail::gaussian_mean(*gauss_);
    if constexpr (std::same_as<T, double>)
      if (mix_) return detail::mixture_mean(*mix_);
    double s = 0.0;
    if (weights_.empty()) {
      for (const T& v : values_) s += static_cast<double>(v);
      return s / static_cast<double>(values_.size());
    }
    for (std::size_t i = 0; i < values_.size(); ++i)
      s += weights_[i] * static_cast<double>(values_[i]);
    return s;
  }
  std::vector<double> expectation_vector() const requires std::same_as<T, std::vector<double>> {
    if (gauss_) return detail::gaussian_nd_mean(*gauss_); // exact
    std::vector<double> m(values_.front().size(), 0.0);
    for (std::size_t i = 0; i < values_.size(); ++i) {
      const auto& v = values_[i];
      if (v.size() != m.size())
        throw error("the mean of a prob<vector<double>> needs vectors of one size");
      const double w = weight(i);
      for (std::size_t d = 0; d < m.size(); ++d) m[d] += w * v[d];
    }
    return m;
  }

  // ---- type-II helper (spec §3): drop the least likely eps of mass, renormalise ----
  prob& truncate(double eps) {
    detail::check_truncation_eps(eps);
    if (eps == 0.0) return *this;
    if constexpr (detail::has_gaussian_form_v<T>)
      if (gauss_) { // truncation works on the samples
        values_ = values();
        if constexpr (std::same_as<T, double>) density_ = detail::gaussian_density(*gauss_);
        gauss_.reset();
      }
    if constexpr (std::same_as<T, double>)
      if (mix_) {
        values_ = detail::mixture_values(*mix_);
        mix_.reset();
      }
    if (values_.size() <= 1) return *this;
    if (exact_) {
      std::size_t best = 0;
      for (std::size_t i = 1; i < values_.size(); ++i)
        if (weight(i) > weight(best)) best = i;
      std::vector<T> v;
      std::vector<double> p;
      std::vector<std::uint32_t> kept;
      double sum = 0.0;
      for (std::size_t i = 0; i < values_.size(); ++i) {
        if (weight(i) >= eps || i == best) {
          v.push_back(values_[i]);
          p.push_back(weight(i));
          kept.push_back(static_cast<std::uint32_t>(i));
          sum += weight(i);
        }
      }
      for (double& q : p) q /= sum;
      values_ = std::move(v);
      weights_ = std::move(p);
      density_.reset();
      // The kept atoms keep their scores (the renormalisation needs none: losses and
      // expectations are self-normalised, learn.hpp).
      if (scores_) scores_ = detail::gather_scores(scores_, kept);
    } else {
      detail::truncate_sampled(*this, eps);
    }
    return *this;
  }

private:
  struct raw_tag {};
  explicit prob(raw_tag) {}

  template <class It>
  void assign_atoms(It first, It last) {
    std::vector<T> v;
    std::vector<double> p;
    std::size_t i = 0;
    double sum = 0.0;
    for (It it = first; it != last; ++it, ++i) {
      if (!detail::is_finite_value(it->first)) detail::throw_nan_value("an enumeration value");
      detail::check_enumeration_entry(it->second, i);
      v.push_back(it->first);
      p.push_back(it->second);
      sum += it->second;
    }
    if (v.empty()) detail::throw_empty("an enumeration");
    detail::check_enumeration_sum(sum);
    adopt_atoms(std::move(v), std::move(p), sum);
  }

  void adopt_atoms(std::vector<T> v, std::vector<double> p, double sum,
                   detail::scores_ptr scores = {}) {
    if (std::abs(sum - 1.0) > 1e-12)
      for (double& q : p) q /= sum;
    if (scores) {
      std::vector<std::uint32_t> group;
      const std::vector<double> before = p;
      detail::merge_atoms(v, p, &group);
      scores_ = detail::merge_scores(scores, group, before, v.size());
    } else {
      detail::merge_atoms(v, p);
    }
    values_ = std::move(v);
    weights_ = std::move(p);
    exact_ = true;
    if (values_.size() == 1) weights_.clear();
  }

  template <class U>
  friend class prob;
  friend struct detail::prob_access<T>; // snapshots of a replayable run (replay.hpp)

  std::vector<T> values_;
  std::vector<double> weights_;
  bool exact_ = true;
  detail::density_ptr<T> density_;
  detail::scores_ptr scores_;
  // Set only for prob<double> and prob<vector<double>>; values_ is empty while it is.
  detail::gaussian_node_t<T> gauss_;
  detail::mixture_ptr mix_; // set only for prob<double>; at most one of gauss_ and mix_ is set
};

template <class T>
prob(T) -> prob<T>;

// probtrunc(x, eps): truncate() that returns the result (paper Table 1, line 62).
template <class T>
prob<T> probtrunc(prob<T> x, double eps) {
  x.truncate(eps);
  return x;
}
template <class T>
prob<T> truncate(prob<T> x, double eps) {
  x.truncate(eps);
  return x;
}

} // namespace ces
