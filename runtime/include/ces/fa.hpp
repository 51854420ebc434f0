// fa<In, Out>: a function approximator used like a function (paper §3.1, spec §5).
//
//   fa<std::vector<double>, prob<double>> net(twoLayerNeuronet, 24, 1, 6);  // paper §3.1 form
//   fa<std::vector<double>, prob<int>> netLeft(twoLayerNeuronet, 5);        // Table 1: dims
//   inferred prob<double> alpha = net.eval(scan) * M_PI;
//
// Outputs:
//   * double / std::vector<double> — deterministic (the raw outputs);
//   * prob<int> — an exact categorical over 0 .. out_dim-1 (out_dim defaults to 2): softmax of the
//     raw outputs; each atom carries its score (learn.hpp);
//   * prob<double> — a distribution over [0, 1] that can be multimodal: a histogram of
//     fa_histogram_bins bins (softmax of the raw outputs), sampled — N draws stratified over the
//     bins, uniform within a bin; each draw's score is that of its bin;
//   * prob<std::vector<double>> — out_dim such histograms, one per element, drawn independently.
// A prob<> input is evaluated per draw: each input sample gives one output draw, which keeps the
// input sample's weight and score and adds its own.
// Kinds: the shipped ones (approximator_kind), or a user's class implementing ces::approximator,
// given as a factory `(in, raw_out) -> std::unique_ptr<approximator>` (sizes given or inferred)
// or as a ready std::unique_ptr<approximator> (docs/learning.md, "Adding a kind").
// A Table 1 declaration infers the input size at the first eval; later evals of another size,
// and any eval that does not match declared sizes, throw ces::error naming the approximator and
// both sizes. cesc passes the variable's name (fa_name) for weight files and messages.
#pragma once

#include <ces/approximator.hpp>
#include <ces/learn.hpp>
#include <ces/prob.hpp>

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace ces {

// Odd, so that the middle of the output range is a bin's centre: a target there (the mail robot's
// corridor at alpha = pi/2) is drawn without bias; on a bin edge, every draw from the bin below
// would average half a bin low (docs/learning.md).
inline constexpr std::size_t fa_histogram_bins = 33;

struct fa_name {
  const char* name;
};

namespace detail {

// The type-independent part of fa<>; compiled (src/learn/evaluation.cpp).
class fa_core {
public:
  enum class output { plain, categorical, histogram, histograms };
  fa_core(const char* name, output out, approximator_kind kind, std::vector<std::size_t> args);
  // A user kind: made by `make` once the sizes are known (in = 0: inferred at the first eval;
  // out_dim = 0: the output type's default).
  fa_core(const char* name, output out, approximator_factory make, std::size_t in,
          std::size_t out_dim);
  // A user kind, ready made: the sizes are the model's.
  fa_core(const char* name, output out, std::unique_ptr<approximator> model);
  fa_core(const fa_core&) = delete;
  fa_core& operator=(const fa_core&) = delete;
  ~fa_core();

  const std::string& name() const;
  void set_learning_rate(double r);

  // observe_weight: this input row's share of one evaluation in the input statistics.
  std::vector<double> eval_plain(const double* in, std::size_t n, double observe_weight = 1.0);
  prob<int> eval_categorical(const double* in, std::size_t n);
  prob<double> eval_histogram(const double* in, std::size_t n);
  prob<std::vector<double>> eval_histograms(const double* in, std::size_t n);
  prob<std::vector<double>> eval_histograms(const prob<std::vector<double>>& in);
  prob<std::vector<double>> eval_histograms(const prob<double>& in);
  // Per draw of a prob<> input.
  prob<int> eval_categorical(const prob<std::vector<double>>& in);
  prob<double> eval_histogram(const prob<std::vector<double>>& in);
  prob<int> eval_categorical(const prob<double>& in);
  prob<double> eval_histogram(const prob<double>& in);

  const std::shared_ptr<fa_state>& state() const { return state_; }

private:
  void ensure(std::size_t in);
  void check_dims();
  void attach();
  std::size_t raw_outputs() const;
  void check_user_model(const approximator* m, std::size_t in, std::size_t raw) const;
  std::shared_ptr<fa_state> state_;
  output out_;
  approximator_kind kind_ = approximator_kind::linear;
  approximator_factory factory_; // a user kind (empty: a shipped kind_)
  std::vector<std::size_t> structure_;
  std::size_t in_dim_ = 0, out_dim_ = 0; // 0: infer
};

// Every approximator alive in the program (or kept for the weight file), in declaration order.
std::vector<named_approximator> live_approximators();

template <class X>
struct fa_output_kind;
template <>
struct fa_output_kind<double> {
  static constexpr auto value = fa_core::output::plain;
};
template <>
struct fa_output_kind<std::vector<double>> {
  static constexpr auto value = fa_core::output::plain;
};
template <>
struct fa_output_kind<prob<int>> {
  static constexpr auto value = fa_core::output::categorical;
};
template <>
struct fa_output_kind<prob<double>> {
  static constexpr auto value = fa_core::output::histogram;
};
template <>
struct fa_output_kind<prob<std::vector<double>>> {
  static constexpr auto value = fa_core::output::histograms;
};

template <class X>
inline constexpr bool is_fa_input_v =
    std::is_same_v<X, double> || std::is_same_v<X, std::vector<double>> ||
    std::is_same_v<X, prob<double>> || std::is_same_v<X, prob<std::vector<double>>>;
template <class X>
struct is_double_array : std::false_type {};
template <std::size_t N>
struct is_double_array<std::array<double, N>> : std::true_type {};
template <std::size_t N>
struct is_double_array<double[N]> : std::true_type {};

} // namespace detail

// --weights FILE (spec §5), called by the program wrapper around the program:
//   use_weights_file(path) before it runs: reads and checks the file when it exists (ces::error
//     naming the file and the problem otherwise); a missing file is an error outside training
//     mode, and in training mode the start of a new one. From then on every approximator takes
//     its parameters from its entry (by name) when it is created — its shape too, so a Table 1
//     declaration needs no first input — and one the file lacks is an error, never a silent
//     fresh start. Approximators are kept alive until finish_weights().
//   finish_weights() after it: an entry no approximator claimed is an error (nothing saved, the
//     file untouched); in training mode every approximator is saved, atomically.
void use_weights_file(const std::string& path);
void finish_weights();

template <class In, class Out>
class fa {
  static_assert(detail::is_fa_input_v<In> || detail::is_double_array<In>::value,
                "fa<In, Out>: In must be double, std::vector<double>, a fixed array of doubles, "
                "or prob<double> / prob<std::vector<double>>");
  static_assert(std::is_same_v<Out, double> || std::is_same_v<Out, std::vector<double>> ||
                    std::is_same_v<Out, prob<double>> || std::is_same_v<Out, prob<int>> ||
                    std::is_same_v<Out, prob<std::vector<double>>>,
                "fa<In, Out>: Out must be double, std::vector<double>, prob<double>, "
                "prob<std::vector<double>> or prob<int>");
  static constexpr bool prob_input = is_prob_v<In>;

public:
  template <class... Sizes>
  requires(std::is_convertible_v<Sizes, std::size_t>&&...) explicit fa(approximator_kind kind,
                                                                       Sizes... sizes)
      : core_(nullptr, detail::fa_output_kind<Out>::value, kind, {std::size_t(sizes)...}) {}
  template <class... Sizes>
  requires(std::is_convertible_v<Sizes, std::size_t>&&...)
      fa(fa_name name, approximator_kind kind, Sizes... sizes)
      : core_(name.name, detail::fa_output_kind<Out>::value, kind, {std::size_t(sizes)...}) {}
  // A user-defined kind (docs/learning.md, "Adding a kind"): a factory called with the input
  // size and the number of raw outputs, with the sizes given or (Table 1 form) inferred...
  explicit fa(approximator_factory make)
      : core_(nullptr, detail::fa_output_kind<Out>::value, std::move(make), 0, 0) {}
  fa(approximator_factory make, std::size_t in_dim, std::size_t out_dim)
      : core_(nullptr, detail::fa_output_kind<Out>::value, std::move(make), in_dim, out_dim) {}
  fa(fa_name name, approximator_factory make)
      : core_(name.name, detail::fa_output_kind<Out>::value, std::move(make), 0, 0) {}
  fa(fa_name name, approximator_factory make, std::size_t in_dim, std::size_t out_dim)
      : core_(name.name, detail::fa_output_kind<Out>::value, std::move(make), in_dim, out_dim) {}
  // ... or a ready instance, whose sizes are its own.
  explicit fa(std::unique_ptr<approximator> model)
      : core_(nullptr, detail::fa_output_kind<Out>::value, std::move(model)) {}
  fa(fa_name name, std::unique_ptr<approximator> model)
      : core_(name.name, detail::fa_output_kind<Out>::value, std::move(model)) {}

  // Any contiguous run of doubles.
  Out eval(const std::vector<double>& in) { return eval_raw(in.data(), in.size()); }
  template <std::size_t N>
  Out eval(const double (&in)[N]) {
    return eval_raw(in, N);
  }
  template <std::size_t N>
  Out eval(const std::array<double, N>& in) {
    return eval_raw(in.data(), N);
  }
  Out eval(double in) { return eval_raw(&in, 1); }
  // A prob<> input, per draw.
  Out eval(const prob<std::vector<double>>& in) requires(
      prob_input && !std::is_same_v<Out, double> && !std::is_same_v<Out, std::vector<double>>) {
    return eval_prob(in);
  }
  Out eval(const prob<double>& in) requires(prob_input && !std::is_same_v<Out, double> &&
                                            !std::is_same_v<Out, std::vector<double>>) {
    return eval_prob(in);
  }

  void learning_rate(double r) { core_.set_learning_rate(r); }
  const std::string& name() const { return core_.name(); }
  approximator& model() { return *core_.state()->model; }
  // The approximator's training state (pending gradient, optimiser): for tests and tools.
  detail::fa_state& detail_state() { return *core_.state(); }

private:
  Out eval_raw(const double* in, std::size_t n) {
    if constexpr (std::is_same_v<Out, double>)
      return core_.eval_plain(in, n).at(0);
    else if constexpr (std::is_same_v<Out, std::vector<double>>)
      return core_.eval_plain(in, n);
    else if constexpr (std::is_same_v<Out, prob<int>>)
      return core_.eval_categorical(in, n);
    else if constexpr (std::is_same_v<Out, prob<std::vector<double>>>)
      return core_.eval_histograms(in, n);
    else
      return core_.eval_histogram(in, n);
  }
  template <class P>
  Out eval_prob(const P& in) {
    if (in.size() == 1) {
      if constexpr (std::is_same_v<P, prob<double>>)
        return eval_raw(&in.values()[0], 1);
      else
        return eval_raw(in.values()[0].data(), in.values()[0].size());
    }
    if constexpr (std::is_same_v<Out, prob<int>>)
      return core_.eval_categorical(in);
    else if constexpr (std::is_same_v<Out, prob<std::vector<double>>>)
      return core_.eval_histograms(in);
    else
      return core_.eval_histogram(in);
  }

  detail::fa_core core_;
};

} // namespace ces
