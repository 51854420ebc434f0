// The shipped approximator kinds (spec §5): twoLayerNeuronet and linear.
//
// Parameter layout (flat, documented in docs/learning.md because weight files store it as is):
//   twoLayerNeuronet (in I, hidden H, out O):
//     W1  H x I, row-major   (W1[j][i] at j*I + i)
//     b1  H
//     W2  O x H, row-major   (at H*I + H + o*H + j)
//     b2  O
//     h = tanh(W1 in + b1),  out = W2 h + b2   (raw outputs: linear, no squashing)
//   linear (in I, out O):
//     W   O x I, row-major, then b  O;        out = W in + b
//
// Initialisation: a std::mt19937_64 seeded with `seed` (its own, not the sampling engine), weights
// uniform in [-a, a] with Glorot/Xavier's a = sqrt(6 / (fan_in + fan_out)) per layer, drawn in the
// flat order above; biases 0. The uniform variate is formed from the engine's 64-bit output by
// hand ((x >> 11) * 2^-53), not with std::uniform_real_distribution, whose algorithm differs
// between standard libraries: the same seed gives the same parameters everywhere.
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace ces {
namespace {

using row_matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using cmatrix_map = Eigen::Map<const row_matrix>;
using matrix_map = Eigen::Map<row_matrix>;
using cvector_map = Eigen::Map<const Eigen::VectorXd>;
using vector_map = Eigen::Map<Eigen::VectorXd>;

// a * b + c with overflow refused (sizes come from user declarations).
std::size_t checked_mul_add(std::size_t a, std::size_t b, std::size_t c, const char* kind) {
  constexpr std::size_t limit = std::size_t(1) << 40; // far beyond any sensible network
  if (a > limit || b > limit || (b != 0 && a > (limit - c) / b))
    throw error(std::string(kind) + ": too many parameters (" + std::to_string(a) + " x " +
                std::to_string(b) + " + " + std::to_string(c) + ")");
  return a * b + c;
}

void glorot_fill(std::mt19937_64& gen, double* w, std::size_t count, std::size_t fan_in,
                 std::size_t fan_out) {
  const double a = std::sqrt(6.0 / double(fan_in + fan_out));
  for (std::size_t k = 0; k < count; ++k) {
    const double u = double(gen() >> 11) * 0x1.0p-53; // [0, 1)
    w[k] = a * (2.0 * u - 1.0);
  }
}

class two_layer final : public approximator {
public:
  two_layer(std::size_t in, std::size_t hidden, std::size_t out, unsigned long long seed)
      : in_(in), hid_(hidden), out_(out) {
    const std::size_t first = checked_mul_add(hidden, in, hidden, "twoLayerNeuronet");
    const std::size_t second = checked_mul_add(out, hidden, out, "twoLayerNeuronet");
    if (first > (std::size_t(1) << 40) - second)
      throw error("twoLayerNeuronet: too many parameters");
    p_.assign(first + second, 0.0);
    std::mt19937_64 gen(seed);
    glorot_fill(gen, w1(), hid_ * in_, in_, hid_);
    glorot_fill(gen, w2(), out_ * hid_, hid_, out_);
  }

  std::string kind() const override { return "twoLayerNeuronet"; }
  std::size_t input_size() const override { return in_; }
  std::size_t output_size() const override { return out_; }
  std::vector<std::size_t> shape() const override { return {in_, hid_, out_}; }
  std::span<double> parameters() override { return p_; }
  std::span<const double> parameters() const override { return p_; }

  void forward(const double* in, double* out) const override {
    thread_local std::vector<double> h;
    h.resize(hid_);
    hidden(in, h.data());
    const auto H = Eigen::Index(hid_), O = Eigen::Index(out_);
    vector_map y(out, O);
    y.noalias() = cmatrix_map(w2(), O, H) * cvector_map(h.data(), H);
    y += cvector_map(b2(), O);
  }

  void backward(const double* in, const double* v, double* grad) const override {
    thread_local std::vector<double> hbuf, ubuf;
    hbuf.resize(hid_);
    ubuf.resize(hid_);
    hidden(in, hbuf.data());
    const auto I = Eigen::Index(in_), H = Eigen::Index(hid_), O = Eigen::Index(out_);
    const cvector_map x(in, I), h(hbuf.data(), H), vv(v, O);
    const std::size_t o_b1 = hid_ * in_, o_w2 = o_b1 + hid_, o_b2 = o_w2 + out_ * hid_;
    // Output layer: dL/dW2 = v h^T, dL/db2 = v.
    matrix_map(grad + o_w2, O, H).noalias() += vv * h.transpose();
    vector_map(grad + o_b2, O) += vv;
    // Back through tanh: u = (W2^T v) .* (1 - h^2).
    vector_map u(ubuf.data(), H);
    u.noalias() = cmatrix_map(w2(), O, H).transpose() * vv;
    u.array() *= 1.0 - h.array().square();
    matrix_map(grad, H, I).noalias() += u * x.transpose();
    vector_map(grad + o_b1, H) += u;
  }

private:
  // h = tanh(W1 in + b1)
  void hidden(const double* in, double* h) const {
    const auto I = Eigen::Index(in_), H = Eigen::Index(hid_);
    vector_map hv(h, H);
    hv.noalias() = cmatrix_map(w1(), H, I) * cvector_map(in, I);
    hv += cvector_map(b1(), H);
    hv = hv.array().tanh().matrix();
  }
  double* w1() { return p_.data(); }
  double* w2() { return p_.data() + hid_ * in_ + hid_; }
  const double* w1() const { return p_.data(); }
  const double* b1() const { return p_.data() + hid_ * in_; }
  const double* w2() const { return p_.data() + hid_ * in_ + hid_; }
  const double* b2() const { return p_.data() + hid_ * in_ + hid_ + out_ * hid_; }

  std::size_t in_, hid_, out_;
  std::vector<double> p_;
};

class linear_map final : public approximator {
public:
  linear_map(std::size_t in, std::size_t out, unsigned long long seed) : in_(in), out_(out) {
    p_.assign(checked_mul_add(out, in, out, "linear"), 0.0);
    std::mt19937_64 gen(seed);
    glorot_fill(gen, p_.data(), out_ * in_, in_, out_);
  }

  std::string kind() const override { return "linear"; }
  std::size_t input_size() const override { return in_; }
  std::size_t output_size() const override { return out_; }
  std::vector<std::size_t> shape() const override { return {in_, out_}; }
  std::span<double> parameters() override { return p_; }
  std::span<const double> parameters() const override { return p_; }

  void forward(const double* in, double* out) const override {
    const auto I = Eigen::Index(in_), O = Eigen::Index(out_);
    vector_map y(out, O);
    y.noalias() = cmatrix_map(p_.data(), O, I) * cvector_map(in, I);
    y += cvector_map(p_.data() + out_ * in_, O);
  }

  void backward(const double* in, const double* v, double* grad) const override {
    const auto I = Eigen::Index(in_), O = Eigen::Index(out_);
    const cvector_map x(in, I), vv(v, O);
    matrix_map(grad, O, I).noalias() += vv * x.transpose();
    vector_map(grad + out_ * in_, O) += vv;
  }

private:
  std::size_t in_, out_;
  std::vector<double> p_;
};

std::string sizes_text(std::size_t in, std::size_t out) {
  return "(inputs " + std::to_string(in) + ", outputs " + std::to_string(out) + ")";
}

} // namespace

std::unique_ptr<approximator> make_approximator(approximator_kind kind, std::size_t in,
                                                std::size_t out,
                                                const std::vector<std::size_t>& hidden,
                                                unsigned long long seed) {
  const char* name = kind == approximator_kind::twoLayerNeuronet ? "twoLayerNeuronet"
                     : kind == approximator_kind::linear         ? "linear"
                                                                 : nullptr;
  if (!name) throw error("unknown approximator kind " + std::to_string(int(kind)));
  if (in == 0 || out == 0)
    throw error(std::string(name) + ": the number of inputs and of outputs must be at least 1 " +
                sizes_text(in, out));
  switch (kind) {
  case approximator_kind::twoLayerNeuronet:
    if (hidden.size() != 1)
      throw error("twoLayerNeuronet takes one structure parameter (the hidden units), got " +
                  std::to_string(hidden.size()));
    if (hidden[0] == 0)
      throw error("twoLayerNeuronet: the number of hidden units must be at least 1, got 0");
    return std::make_unique<two_layer>(in, hidden[0], out, seed);
  case approximator_kind::linear:
    if (!hidden.empty())
      throw error("linear takes no structure parameters, got " + std::to_string(hidden.size()));
    return std::make_unique<linear_map>(in, out, seed);
  }
  throw error("unknown approximator kind"); // unreachable
}

} // namespace ces
