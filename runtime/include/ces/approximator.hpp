// The function-approximator interface (spec §5): what a kind of approximator implements, so
// that fa<In, Out> can evaluate it and the learning machinery can train it.
//
// Design: an approximator maps an input vector of input_size() doubles to a vector of
// output_size() raw outputs (for a prob<> output these are logits: fa<> turns them into a
// histogram or a categorical). Training never needs the Jacobian itself, only
// vector-Jacobian products J(in)^T v, which a network computes by one backward pass: gradients
// are kept factored as "coefficients on the raw outputs at a recorded input" until a train()
// call combines them (docs/learning.md, "Factored"). Parameters are one flat
// vector so that optimisers and weight files treat every kind alike. No Eigen here: kinds are
// compiled.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace ces {

class approximator {
public:
  virtual ~approximator() = default;

  // The kind's name as written in a declaration ("twoLayerNeuronet", "linear").
  virtual std::string kind() const = 0;
  virtual std::size_t input_size() const = 0;
  virtual std::size_t output_size() const = 0;
  // Shape description for weight files, e.g. {in, hidden, out}.
  virtual std::vector<std::size_t> shape() const = 0;

  // All trainable parameters, flat.
  virtual std::span<double> parameters() = 0;
  virtual std::span<const double> parameters() const = 0;

  // out[0 .. output_size()) = f(in[0 .. input_size())), a function of `in` and the parameters
  // alone: outside training mode the draws of a prob<> input with the same bits share one call.
  virtual void forward(const double* in, double* out) const = 0;
  // grad[0 .. parameters().size()) += J(in)^T v, with v of output_size() entries and J the
  // Jacobian of the raw outputs with respect to the parameters at `in`.
  virtual void backward(const double* in, const double* v, double* grad) const = 0;
};

// The kinds the runtime ships. A user's kind is any class implementing `approximator`, passed
// to fa<>'s constructor as a factory or as a ready instance (see fa.hpp, docs/learning.md
// "Adding a kind").
enum class approximator_kind { twoLayerNeuronet, linear };
// A user kind's factory: fa<> calls it once, when it knows its sizes, with the input size and
// the number of *raw* outputs it needs (Out = double / vector<double>: out_dim; prob<int>: the
// number of classes; prob<double>: fa_histogram_bins; prob<vector<double>>: fa_histogram_bins
// per element). The result must have exactly these sizes and a non-empty kind() (ces::error
// naming the approximator otherwise). It initialises its own parameters.
using approximator_factory =
    std::function<std::unique_ptr<approximator>(std::size_t in, std::size_t raw_out)>;
inline constexpr approximator_kind twoLayerNeuronet = approximator_kind::twoLayerNeuronet;
inline constexpr approximator_kind linear = approximator_kind::linear;

// Makes an approximator of a shipped kind. `hidden` are the kind's structure parameters
// (twoLayerNeuronet: one number, the hidden units; linear: none). `seed` initialises the
// parameters (small random weights); the same seed gives the same parameters.
// Throws ces::error for bad sizes (0 inputs or outputs, missing or extra structure parameters).
std::unique_ptr<approximator> make_approximator(approximator_kind kind, std::size_t in,
                                                std::size_t out,
                                                const std::vector<std::size_t>& hidden,
                                                unsigned long long seed);

// Optimiser: Adam with bias correction, one state per approximator (robust default for online
// training with noisy gradients). step() applies one update from a gradient of the loss.
class optimizer {
public:
  explicit optimizer(std::size_t parameter_count, double learning_rate = 1e-3);
  void set_learning_rate(double r);
  double learning_rate() const { return rate_; }
  // parameters -= update(gradient); gradients whose norm exceeds `clip` are scaled down to it.
  void step(std::span<double> parameters, std::span<const double> gradient);

private:
  double rate_;
  double beta1_ = 0.9, beta2_ = 0.999, eps_ = 1e-8, clip_ = 10.0;
  unsigned long long t_ = 0;
  std::vector<double> m_, v_;
};

// Weight files (spec §5): one JSON document with, per approximator name, its kind, shape and
// parameters, and an integrity check over the whole content.
struct named_approximator {
  std::string name;
  approximator* fa;
};
// Writes atomically (temporary file in the same directory, then rename): a crash never leaves a
// half-written file, and the previous file stays intact until the rename.
void save_weights(const std::string& path, const std::vector<named_approximator>& fas);
// Loads into the given approximators. A file that does not parse, fails its integrity check,
// lacks one of the names, has a name the program does not declare, or has another kind or shape
// throws ces::error naming the file, the approximator and the mismatch; nothing is changed then
// (all parameters are checked before any is written) and the file is left untouched.
void load_weights(const std::string& path, const std::vector<named_approximator>& fas);

// A weight file read and checked once (format, integrity), whose entries approximators claim by
// name as they are created: a Table 1 declaration knows its shape only from its first input, or
// from its entry. Used for --weights (fa.hpp).
class weight_store {
public:
  // Reads and checks `path`; throws ces::error naming the file and the problem.
  explicit weight_store(const std::string& path);
  ~weight_store();
  weight_store(const weight_store&) = delete;
  weight_store& operator=(const weight_store&) = delete;

  const std::string& path() const;
  // The entry's kind and shape, or false when the file has no entry of that name.
  bool find(const std::string& name, std::string& kind, std::vector<std::size_t>& shape) const;
  // Copies the entry's parameters into `fa` after checking its kind and shape (ces::error naming
  // the file, the approximator and the mismatch; `fa` unchanged then) and marks it claimed.
  void load_into(const std::string& name, approximator& fa);
  // Entries no approximator has claimed.
  std::vector<std::string> unclaimed() const;

private:
  struct impl;
  std::unique_ptr<impl> impl_;
};

} // namespace ces
