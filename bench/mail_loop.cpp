// The mail robot's control loop: examples/mail.ces itself against the same loop written by hand.
//
// mail_loop_ces runs the real program. bench/CMakeLists.txt translates examples/mail.ces with
// `cesc --entry ces_mail_program`, so the program's main() is ces_mail_program() below. A bench
// robot (a ces::robot installed with ces::set_robot) hands it fixed synthetic sensor data and
// throws ces::time_up at the (K + 1)-th scan, which ends the program after K control cycles. One
// benchmark iteration is one run of the program from its first statement (the nets made, the
// state initialised) to time_up: seed 1, evaluation mode, N = 1000 samples, untrained nets.
//
// mail_loop_baseline is the same loop in plain C++ (hand_written_mail_loop): std::vector
// particles, <random>, libm and the hand-written MLP of handwritten.hpp, statement by statement
// as mail.ces has them, against the same bench robot.
//
// Same work on both sides:
//  - the baseline's nets start from the program's parameters (captured from the running program
//    through the runtime's approximator registry), so both see the same output distributions;
//  - the image is one on which netLeft's probability of a raised arm is clearly above 0.5, so
//    the program and the baseline both read a request for A in every frame, push the goals after
//    5 equal frames and navigate from the 6th cycle on; A lies beyond the nets' range of y, so
//    the goal is never reached: 5 waiting cycles, then K - 5 navigation cycles (the counter
//    `navigation_cycles` counts the SETVEL calls on both sides and must read K - 5);
//  - the odometry is a straight drive (no rotation), so the heading stays where netSonar puts
//    it and the orientation update (`if (fabs(cos(heading)) < 0.7)`) takes the same branch on
//    both sides (the counter `orientation_updates` counts the baseline's, per run).
//
// The reported time is per control cycle: each iteration's time divided by K
// (state.SetIterationTime with UseManualTime).
//
// Over ~400 lines: the baseline is the whole loop of mail.ces written by hand, which is the
// point of the comparison; it cannot be shorter than the program it stands for.
#include <ces/ces.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "handwritten.hpp"

int ces_mail_program(); // examples/mail.ces's main (cesc --entry ces_mail_program)

namespace {

using namespace ces::handwritten;

constexpr int cycles_per_run = 100; // K
constexpr std::size_t samples = 1000;

// What the bench robot reports: fixed every cycle.
struct mail_inputs {
  std::array<double, ces::sonar_count> scan{};
  ces::odometry_reading odometry;
  std::array<double, ces::image_pixels> image{};
  ces::robot_constants constants;
  std::map<ces::target_channel, double> targets;
};

// Fixed synthetic data; K scans, then ces::time_up. Counts its velocity commands.
class bench_robot final : public ces::robot {
public:
  explicit bench_robot(const mail_inputs& in, int cycles) : in_(in), cycles_(cycles) {}
  void get_sonar(std::span<double, ces::sonar_count> r) override {
    if (scans_ == cycles_) throw ces::time_up();
    ++scans_;
    if (scans_ == 2 && at_second_scan) at_second_scan();
    std::copy(in_.scan.begin(), in_.scan.end(), r.begin());
  }
  ces::odometry_reading get_odometry() override { return in_.odometry; }
  void get_image(std::span<double, ces::image_pixels> p) override {
    std::copy(in_.image.begin(), in_.image.end(), p.begin());
  }
  void set_velocity(double, double) override { ++velocity_commands; }
  void horn() override {}
  bool get_button() override { return true; }
  double target(ces::target_channel c) override { return in_.targets.at(c); }
  ces::robot_constants constants() const override { return in_.constants; }
  double time() const override { return 0.5 * scans_; }

  int velocity_commands = 0;
  std::function<void()> at_second_scan; // runs inside the program, after every net's first eval

private:
  const mail_inputs& in_;
  int cycles_;
  int scans_ = 0;
};

// One of the program's approximators: its shape and its flat parameters.
struct net_parameters {
  std::size_t in = 0, hidden = 0, out = 0;
  std::vector<double> p;
};
using program_nets = std::map<std::string, net_parameters>;

// Runs the program for `cycles` cycles on `in`; false when it ended other than by time_up.
bool run_mail_program(const mail_inputs& in, int cycles, bench_robot** robot_out = nullptr,
                      std::function<void()> at_second_scan = {}) {
  ces::seed(1);
  auto r = std::make_unique<bench_robot>(in, cycles);
  r->at_second_scan = std::move(at_second_scan);
  if (robot_out) *robot_out = r.get();
  ces::set_robot(std::move(r));
  try {
    ces_mail_program();
  } catch (const ces::time_up&) {
    return true;
  }
  return false;
}

// The program's nets as it makes them (seed 1): shapes and initial parameters read from the
// runtime's registry at the second scan. Their input statistics must be empty (evaluation mode
// of untrained nets: inputs are used as they are), which the hand-written MLP assumes.
program_nets capture_program_nets(const mail_inputs& in) {
  program_nets nets;
  run_mail_program(in, 2, nullptr, [&] {
    for (const auto& [name, fa] : ces::detail::live_approximators()) {
      const auto p = fa->parameters();
      if (fa->kind() == "inputStandardizer") {
        if (p.back() != 0.0) throw ces::error("mail_loop: " + name + " has input statistics");
        continue;
      }
      if (fa->kind() != "twoLayerNeuronet")
        throw ces::error("mail_loop: " + name + " is a " + fa->kind() + ", not a twoLayerNeuronet");
      const auto s = fa->shape();
      nets[name] = {s[0], s[1], s[2], std::vector<double>(p.begin(), p.end())};
    }
  });
  for (const char* name : {"netSonar", "netX", "netY", "netLeft", "netRight"})
    if (!nets.count(name)) throw ces::error(std::string("mail_loop: the program has no ") + name);
  return nets;
}

mlp make_net(const program_nets& nets, const char* name) {
  const net_parameters& n = nets.at(name);
  return mlp(n.in, n.hidden, n.out, n.p);
}

// The bench's world: home at (150, 300) cm, B 20 m up the corridor, A beyond the nets' range of
// y (YSPAN spans home to B), so the robot heads for A without ever reaching it.
mail_inputs make_inputs() {
  mail_inputs in;
  in.odometry = {0.0, 10.0}; // a straight drive, 10 cm per cycle
  in.constants = {150.0, 300.0, 150.0, 1.0e6, 150.0, 2300.0, 40.0, 0.5};
  in.targets = {{ces::target_channel::x, 150.0},          {ces::target_channel::y, 400.0},
                {ces::target_channel::theta, M_PI / 2},   {ces::target_channel::alpha, M_PI / 2},
                {ces::target_channel::gesture_left, 1.0}, {ces::target_channel::gesture_right, 0.0},
                {ces::target_channel::gesture, 1.0}};
  return in;
}

// The scan: the first of a fixed series (180 + 150 sin(k / 2 + phase) cm, some ranges beyond
// 3 m) whose most probable orientation under netSonar (the program's initial parameters) lies
// well inside the orientation update's window (|cos| < 0.35 against the program's 0.7), so that
// the filter, which settles on that orientation, updates alpha in every cycle on both sides. At
// the window's edge the heading settles onto the edge itself and the update's branch flips from
// cycle to cycle, differently on each side.
void choose_scan(mail_inputs& in, const program_nets& nets) {
  mlp sonar = make_net(nets, "netSonar");
  for (int j = 0; j < 64; ++j) {
    double scanM[ces::sonar_count];
    for (std::size_t k = 0; k < ces::sonar_count; ++k) {
      in.scan[k] = 180.0 + 150.0 * std::sin(0.5 * double(k) + 0.3 + 0.4 * j);
      scanM[k] = in.scan[k] / 100.0;
    }
    sonar.forward(scanM);
    const auto mode = std::max_element(sonar.out.begin(), sonar.out.end()) - sonar.out.begin();
    if (std::fabs(std::cos(M_PI * (double(mode) + 0.5) / double(sonar.out.size()))) < 0.35) return;
  }
  throw ces::error("mail_loop: no scan of the series puts netSonar's orientation in the window");
}

// The image: the first of a fixed series of random images on which netLeft (the program's
// initial parameters) gives a raised arm a probability above 0.55 (clear of 0.5 by far more than
// rounding), so that both sides read the request in every frame.
void choose_image(mail_inputs& in, const program_nets& nets) {
  mlp left = make_net(nets, "netLeft");
  for (std::uint64_t seed = 1; seed <= 64; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (double& p : in.image) p = u(rng);
    left.forward(in.image.data());
    left.softmax();
    if (left.out[1] > 0.55) return;
  }
  throw ces::error("mail_loop: no image of the series makes netLeft read a raised arm");
}

struct mail_setup {
  mail_inputs inputs;
  program_nets nets;
};
const mail_setup& setup() {
  static const mail_setup s = [] {
    sample_count n(samples);
    ces::set_training(false);
    mail_setup m;
    m.inputs = make_inputs();
    m.nets = capture_program_nets(m.inputs);
    choose_scan(m.inputs, m.nets);
    choose_image(m.inputs, m.nets);
    ces::set_robot(nullptr);
    return m;
  }();
  return s;
}

// ---- the loop by hand ----------------------------------------------------------------------

// Errors of the estimates against the teacher's targets (what the program's train() lines
// record outside training mode).
struct error_sum {
  double sum_sq = 0.0;
  void add(double e) { sum_sq += e * e; }
};

// examples/mail.ces's loop by hand: N particles each for alpha, theta, x and y, equally
// weighted (every multiply and truncate resamples).
struct hand_written_mail_loop {
  static constexpr std::size_t N = samples;
  ces::robot& robot;
  mlp netSonar, netX, netY, netLeft, netRight;
  std::mt19937_64 rng{1};
  std::uniform_real_distribution<double> u01{0.0, 1.0};
  std::normal_distribution<double> g01{0.0, 1.0};
  std::vector<double> alpha, theta, x, y, alphaLocal, xLocal, yLocal, rotation, transl, w, tmp;
  std::vector<double> newSonar; // N x 24, row-major
  std::vector<int> shift;
  std::vector<std::size_t> order;
  binned_kde kde;
  error_sum alphaError, xError, yError, leftError, rightError;
  int orientation_updates = 0;

  hand_written_mail_loop(ces::robot& r, const program_nets& nets)
      : robot(r), netSonar(make_net(nets, "netSonar")), netX(make_net(nets, "netX")),
        netY(make_net(nets, "netY")), netLeft(make_net(nets, "netLeft")),
        netRight(make_net(nets, "netRight")), alpha(N), theta(N), x(N), y(N), alphaLocal(N),
        xLocal(N), yLocal(N), rotation(N), transl(N), w(N), tmp(N), newSonar(N * 24), shift(N),
        order(N) {}

  // multiply(a, b): a's particles weighted by b's kernel density, resampled (kept as they are
  // when no particle has any density).
  void multiply(std::vector<double>& a, const std::vector<double>& b) {
    kde.build(b, 1e-9);
    double sum = 0.0;
    for (std::size_t i = 0; i < N; ++i) sum += (w[i] = kde(a[i]));
    if (!(sum > 0.0)) return;
    resample_systematic(a, w, u01(rng), tmp);
    a.swap(tmp);
  }
  // truncate(a, eps): the eps share of particles with the lowest kernel density dropped, N
  // resampled from the rest.
  void truncate(std::vector<double>& a, double eps) {
    kde.build(a, 1e-9);
    for (std::size_t i = 0; i < N; ++i) w[i] = kde(a[i]);
    std::iota(order.begin(), order.end(), std::size_t(0));
    const std::size_t drop = std::size_t(eps * double(N));
    std::nth_element(order.begin(), order.begin() + long(drop), order.end(),
                     [&](std::size_t p, std::size_t q) { return w[p] < w[q]; });
    std::fill(w.begin(), w.end(), 1.0);
    for (std::size_t j = 0; j < drop; ++j) w[order[j]] = 0.0;
    resample_systematic(a, w, u01(rng), tmp);
    a.swap(tmp);
  }
  // N draws of a net's histogram (its softmax over out.size() bins of [0, 1]): stratified over
  // the bins, uniform within one, into out[k] = scale * draw + offset.
  void draw_stratified(const std::vector<double>& p, double scale, double offset,
                       std::vector<double>& out) {
    const double bins = double(p.size()), pos0 = u01(rng);
    double cum = p[0];
    std::size_t b = 0;
    for (std::size_t k = 0; k < N; ++k) {
      const double pos = (double(k) + pos0) / double(N);
      while (pos >= cum && b + 1 < p.size()) cum += p[++b];
      out[k] = scale * (double(b) + u01(rng)) / bins + offset;
    }
  }
  // One draw of a net's histogram.
  double draw_one(const std::vector<double>& p) {
    double u = u01(rng);
    std::size_t b = 0;
    for (; b + 1 < p.size(); ++b) {
      u -= p[b];
      if (u < 0.0) break;
    }
    return (double(b) + u01(rng)) / double(p.size());
  }
  // xLocal = net.eval(newSonar) * span + lo: per particle a forward pass and a draw, or one
  // forward pass and N stratified draws when every particle has the same scan.
  void eval_per_particle(mlp& net, bool same_scan, double span, double lo,
                         std::vector<double>& out) {
    if (same_scan) {
      net.forward(&newSonar[0]);
      net.softmax();
      draw_stratified(net.out, span, lo, out);
      return;
    }
    for (std::size_t k = 0; k < N; ++k) {
      net.forward(&newSonar[k * 24]);
      net.softmax();
      out[k] = span * draw_one(net.out) + lo;
    }
  }
  double mean(const std::vector<double>& v) const {
    double s = 0.0;
    for (double e : v) s += e;
    return s / double(N);
  }

  // Runs until the robot throws ces::time_up.
  void run() {
    const ces::robot_constants c = robot.constants();
    const double XLO = c.xhome - 200.0, XSPAN = 400.0;
    const double YLO = c.yhome - 300.0, YSPAN = c.yb - c.yhome + 600.0;
    double scan[24], scanM[24], image[ces::image_pixels];
    struct {
      double x, y, dir;
    } stack[3];
    int numGoals = 0, activeGoal = 0, request = 0, lastRequest = 0, seen = 0;
    for (auto& a : alpha) a = M_PI * u01(rng);
    for (auto& a : theta) a = M_PI * u01(rng);
    std::fill(x.begin(), x.end(), c.xhome);
    std::fill(y.begin(), y.end(), c.yhome);

    for (;;) {
      // Localisation.
      robot.get_sonar(std::span<double, 24>(scan, 24));
      for (int k = 0; k < 24; ++k) scanM[k] = std::min(scan[k], 800.0) / 100.0;
      netSonar.forward(scanM);
      netSonar.softmax();
      draw_stratified(netSonar.out, M_PI, 0.0, alphaLocal);
      double sinSum = 0.0, cosSum = 0.0;
      for (std::size_t i = 0; i < N; ++i) {
        sinSum += std::sin(theta[i]);
        cosSum += std::cos(theta[i]);
      }
      const double heading = std::atan2(sinSum / double(N), cosSum / double(N));
      if (std::fabs(std::cos(heading)) < 0.7) {
        multiply(alpha, alphaLocal);
        ++orientation_updates;
      }
      for (std::size_t i = 0; i < N; ++i)
        theta[i] = std::cos(alpha[i] - heading) >= 0.0 ? alpha[i] : alpha[i] + M_PI;
      bool same_scan = true;
      for (std::size_t k = 0; k < N; ++k) {
        const int s = int(std::floor((theta[k] - M_PI / 2) / M_PI * 12.0 + 0.5));
        shift[k] = s;
        same_scan = same_scan && s == shift[0];
        for (int m = 0; m < 24; ++m)
          newSonar[k * 24 + std::size_t(m)] = scanM[((m + s) % 24 + 24) % 24];
      }
      eval_per_particle(netX, same_scan, XSPAN, XLO, xLocal);
      eval_per_particle(netY, same_scan, YSPAN, YLO, yLocal);
      multiply(x, xLocal);
      multiply(y, yLocal);

      const ces::odometry_reading odo = robot.get_odometry();
      const double rotSd = 0.15 * std::fabs(odo.rotation) + 0.0005 * std::fabs(odo.transl) + 0.002;
      for (auto& r : rotation) r = odo.rotation + rotSd * g01(rng);
      for (std::size_t i = 0; i < N; ++i) {
        alpha[i] += rotation[i];
        if (alpha[i] < 0.0) alpha[i] += M_PI;
        if (alpha[i] >= M_PI) alpha[i] -= M_PI;
      }
      for (std::size_t i = 0; i < N; ++i) {
        theta[i] += rotation[i];
        if (theta[i] < 0.0) theta[i] += 2.0 * M_PI;
        if (theta[i] >= 2.0 * M_PI) theta[i] -= 2.0 * M_PI;
      }
      truncate(theta, 0.01);
      robot.note_estimate(ces::target_channel::theta, mean(theta),
                          robot.target(ces::target_channel::theta));
      const double transSd = 0.03 * std::fabs(odo.transl) + 0.5;
      for (auto& t : transl) t = odo.transl + transSd * g01(rng);
      const double sideSd = 0.2 * std::fabs(odo.transl) + 0.5;
      for (std::size_t i = 0; i < N; ++i) {
        x[i] += transl[i] * std::cos(theta[i]) + sideSd * g01(rng);
        y[i] += transl[i] * std::sin(theta[i]);
      }
      truncate(x, 0.01);
      truncate(y, 0.01);

      const double alphaMean = mean(alpha);
      double alphaVar = 0.0;
      for (double a : alpha) alphaVar += (a - alphaMean) * (a - alphaMean);
      double alphaSpread = std::sqrt(alphaVar / double(N));
      robot.note_trace_values("alphaSpread", {&alphaSpread, 1});

      // Gesture interface and scheduler.
      robot.get_image(std::span<double, ces::image_pixels>(image, ces::image_pixels));
      robot.note_trace_values("image", image);
      netLeft.forward(image);
      netLeft.softmax();
      const double pLeft = netLeft.out[1];
      netRight.forward(image);
      netRight.softmax();
      const double pRight = netRight.out[1];
      request = (pLeft > 0.5) + 2 * (pRight > 0.5);
      seen = request == lastRequest ? seen + 1 : 1;
      lastRequest = request;
      if (numGoals == 0) {
        if (request > 0 && seen >= 5) {
          if (request & 1) stack[numGoals++] = {c.xa, c.ya, 1.0};
          if (request & 2) stack[numGoals++] = {c.xb, c.yb, 1.0};
          stack[numGoals++] = {c.xhome, c.yhome, -1.0};
          activeGoal = 0;
        }
      } else if (stack[activeGoal].dir * (mean(y) - stack[activeGoal].y) > 0.0) {
        robot.set_velocity(0, 0);
        activeGoal = (activeGoal + 1) % numGoals;
        if (activeGoal)
          for (robot.horn(); !robot.get_button();) {
          }
        else
          numGoals = 0;
      } else {
        // Navigation.
        const double xGoal = stack[activeGoal].x, yGoal = stack[activeGoal].y;
        double rotSum = 0.0, transSum = 0.0;
        for (std::size_t i = 0; i < N; ++i) {
          const double ahead = std::clamp(yGoal - y[i], -200.0, 200.0);
          const double thetaGoal = std::atan2(ahead, xGoal - x[i]);
          double thetaDiff = thetaGoal - theta[i];
          if (thetaDiff < -M_PI) thetaDiff += 2.0 * M_PI;
          if (thetaDiff > M_PI) thetaDiff -= 2.0 * M_PI;
          rotSum += std::clamp(1.5 * thetaDiff, -c.max_rot_vel, c.max_rot_vel);
          transSum += std::fabs(thetaDiff) > 0.4 ? 0.0 : c.max_trans_vel;
        }
        double v = rotSum / double(N), t = transSum / double(N);
        auto pairRange = [&](int k) {
          double r[4] = {scan[(k + 23) % 24], scan[k % 24], scan[(k + 1) % 24], scan[(k + 2) % 24]};
          std::sort(r, r + 4);
          return r[1];
        };
        const double front =
            std::min({pairRange(22) + 10.0, pairRange(23), pairRange(0), pairRange(1) + 10.0});
        t = std::min(t, std::max(0.0, 0.8 * (front - 20.0)));
        const double diagonal =
            std::min({pairRange(2), pairRange(3), pairRange(20), pairRange(21)});
        t = std::min(t, std::max(0.0, 1.1 * (diagonal - 20.0)));
        const double rightSide = std::min({pairRange(4), pairRange(5), pairRange(6)});
        const double leftSide = std::min({pairRange(17), pairRange(18), pairRange(19)});
        if (t > 0.0 && std::min(leftSide, rightSide) < 20.0) v = leftSide < rightSide ? -0.2 : 0.2;
        const double right = std::min({pairRange(1), pairRange(2), pairRange(3)});
        const double left = std::min({pairRange(20), pairRange(21), pairRange(22)});
        if ((t > 0.0 || front < 40.0 || diagonal < 40.0) && std::min(left, right) < 35.0)
          v = left < right ? -0.3 : 0.3;
        robot.set_velocity(t, v);
      }

      // The training lines outside training mode: each estimate against its target.
      const double alphaTarget = robot.target(ces::target_channel::alpha);
      robot.note_target("alphaTarget", ces::target_channel::alpha, alphaTarget);
      double sx = 0.0, sy = 0.0;
      for (double a : alpha) {
        sx += std::cos(2.0 * a);
        sy += std::sin(2.0 * a);
      }
      double alphaCircular = 0.5 * std::atan2(sy, sx);
      if (alphaCircular < 0.0) alphaCircular += M_PI;
      robot.note_estimate(ces::target_channel::alpha, alphaCircular, alphaTarget);
      alphaError.add(mean(alpha) - alphaTarget);
      const double xTarget = robot.target(ces::target_channel::x);
      robot.note_target("xTarget", ces::target_channel::x, xTarget);
      const double xMean = mean(x);
      robot.note_estimate(ces::target_channel::x, xMean, xTarget);
      xError.add(xMean - xTarget);
      const double yTarget = robot.target(ces::target_channel::y);
      robot.note_target("yTarget", ces::target_channel::y, yTarget);
      const double yMean = mean(y);
      robot.note_estimate(ces::target_channel::y, yMean, yTarget);
      yError.add(yMean - yTarget);
      const double targetLeft = robot.target(ces::target_channel::gesture_left);
      robot.note_target("targetLeft", ces::target_channel::gesture_left, targetLeft);
      robot.note_estimate(ces::target_channel::gesture_left, pLeft, targetLeft);
      leftError.add((pLeft > 0.5 ? 1.0 : 0.0) == targetLeft ? 0.0 : 1.0);
      const double targetRight = robot.target(ces::target_channel::gesture_right);
      robot.note_target("targetRight", ces::target_channel::gesture_right, targetRight);
      robot.note_estimate(ces::target_channel::gesture_right, pRight, targetRight);
      rightError.add((pRight > 0.5 ? 1.0 : 0.0) == targetRight ? 0.0 : 1.0);
    }
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void mail_loop_ces(benchmark::State& state) {
  const mail_setup& s = setup();
  sample_count n(samples);
  ces::set_training(false);
  long navigation = 0;
  for (auto _ : state) {
    bench_robot* robot = nullptr;
    const auto t0 = std::chrono::steady_clock::now();
    const bool ended = run_mail_program(s.inputs, cycles_per_run, &robot);
    state.SetIterationTime(seconds_since(t0) / cycles_per_run);
    if (!ended) {
      state.SkipWithError("examples/mail.ces returned before the robot's time was up");
      break;
    }
    navigation += robot->velocity_commands;
    ces::set_robot(nullptr);
  }
  state.counters["cycles"] = double(state.iterations() * cycles_per_run);
  state.counters["navigation_cycles"] = double(navigation) / double(state.iterations());
}

void mail_loop_baseline(benchmark::State& state) {
  const mail_setup& s = setup();
  long navigation = 0, orientation = 0;
  for (auto _ : state) {
    bench_robot robot(s.inputs, cycles_per_run);
    const auto t0 = std::chrono::steady_clock::now();
    hand_written_mail_loop loop(robot, s.nets);
    try {
      loop.run();
    } catch (const ces::time_up&) {
    }
    state.SetIterationTime(seconds_since(t0) / cycles_per_run);
    benchmark::DoNotOptimize(loop.xError.sum_sq);
    navigation += robot.velocity_commands;
    orientation += loop.orientation_updates;
  }
  state.counters["cycles"] = double(state.iterations() * cycles_per_run);
  state.counters["navigation_cycles"] = double(navigation) / double(state.iterations());
  state.counters["orientation_updates"] = double(orientation) / double(state.iterations());
}

} // namespace

BENCHMARK(mail_loop_ces)->UseManualTime()->Iterations(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(mail_loop_baseline)->UseManualTime()->Iterations(10)->Unit(benchmark::kMicrosecond);
