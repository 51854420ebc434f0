// Input standardisation of the shipped approximator kinds (private to runtime/src/learn).
//
// A robot program hands its nets raw sensor units (sonar in cm, pixels in [0, 1] on a varying
// background), and online training on them with tanh units stalls: large common-mode inputs
// saturate the units or drown the signal. Shipped kinds therefore see each input standardised,
// (x - mean) / sd, with running statistics over every evaluation in training mode (each
// evaluation weighs 1 in total, spread over its rows, so a per-draw evaluation counts once);
// outside training mode they stay as trained. Running means settle (the k-th evaluation moves
// them by 1/k), so the function the net learns stops shifting early in a long training run. The
// statistics are an approximator-shaped record (kind "inputStandardizer", shape {I}, values
// [mean (I), M2 (I), total weight]) so that weight files store and check them like any entry.
#pragma once

#include <ces/approximator.hpp>
#include <ces/config.hpp>
#include <ces/learn.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace ces::detail {

class input_stats final : public approximator {
public:
  explicit input_stats(std::size_t in) : in_(in), p_(2 * in + 1, 0.0), sd_(in) {}
  std::string kind() const override { return "inputStandardizer"; }
  std::size_t input_size() const override { return in_; }
  std::size_t output_size() const override { return in_; }
  std::vector<std::size_t> shape() const override { return {in_}; }
  // Writes through the returned span (a weight file's values) are made before the next forward.
  std::span<double> parameters() override {
    sd_current_ = false;
    return p_;
  }
  std::span<const double> parameters() const override { return p_; }
  void forward(const double* in, double* out) const override {
    if (!sd_current_) update_sd();
    const double* mean = p_.data();
    for (std::size_t i = 0; i < in_; ++i)
      out[i] = sd_[i] > 1e-9 ? (in[i] - mean[i]) / sd_[i] : in[i] - mean[i];
  }
  void backward(const double*, const double*, double*) const override {} // not trained
  // Weighted Welford update with one input row of weight w.
  void observe(const double* x, double w) {
    double* mean = p_.data();
    double* m2 = p_.data() + in_;
    double& total = p_[2 * in_];
    sd_current_ = false;
    total += w;
    const double f = w / total;
    for (std::size_t i = 0; i < in_; ++i) {
      const double d = x[i] - mean[i];
      mean[i] += f * d;
      m2[i] += w * d * (x[i] - mean[i]);
    }
  }

private:
  // sd_ = the standard deviations of p_ whenever sd_current_: computed once per change of the
  // statistics, not per evaluation.
  void update_sd() const {
    const double* m2 = p_.data() + in_;
    const double w = p_[2 * in_];
    for (std::size_t i = 0; i < in_; ++i) sd_[i] = w > 0.0 ? std::sqrt(m2[i] / w) : 0.0;
    sd_current_ = true;
  }
  std::size_t in_;
  std::vector<double> p_;
  mutable std::vector<double> sd_;
  mutable bool sd_current_ = false;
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
inline void observe_inputs(fa_state& st, const double* x, double weight) {
  if (st.inputs && training()) static_cast<input_stats*>(st.inputs)->observe(x, weight);
}

} // namespace ces::detail
