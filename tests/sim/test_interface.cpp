// The robot interface: the capital names, GETTARGET's bindings, estimates, time, the report
// and the trace, determinism.
//
// Over ~400 lines: a list of independent test cases of one interface.
#include "support.hpp"
#include "table1_teacher.hpp"

#include <ces/program.hpp>

#include <array>
#include <set>
#include <vector>

using namespace sim_test;

namespace {
constexpr double pi = 3.14159265358979323846;

// Installs a fresh default-style simulator as the current robot.
ces::simulator& install(ces::sim_options o = quiet_options(), ces::world w = ces::default_world()) {
  auto s = std::make_unique<ces::simulator>(std::move(w), std::move(o));
  ces::simulator& ref = *s;
  ces::set_robot(std::move(s));
  return ref;
}
} // namespace

TEST_CASE("interface: the constants are Table 1's, in centimetres") {
  install();
  const ces::world& w = ces::default_world();
  CHECK(XHOME == Approx(w.home.x * 100));
  CHECK(YHOME == Approx(w.home.y * 100));
  CHECK(XA == Approx(w.a.x * 100));
  CHECK(YA == Approx(w.a.y * 100));
  CHECK(XB == Approx(w.b.x * 100));
  CHECK(YB == Approx(w.b.y * 100));
  CHECK(MAXTRANSVEL == Approx(w.robot.max_trans_vel * 100));
  CHECK(MAXROTVEL == Approx(w.robot.max_rot_vel));
  // Table 1's goal tests compare y: home first, then A, then B along the corridor.
  CHECK(YHOME < YA);
  CHECK(YA < YB);
  // The start pose faces into the corridor within Table 1's prior UNIFORM1D(0, pi).
  CHECK(w.home.theta > 0);
  CHECK(w.home.theta < pi);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: GETTARGET binds by the variable's name") {
  ces::simulator& sim = install();
  sim.set_pose({1.25, 7.5, 2.0});
  double xTarget = 0, yTarget = 0, thetaTarget = 0, alphaTarget = 0;
  int targetLeft = 7, targetRight = 7;
  // The runtime binds no names of its own: with the table emptied, Table 1's names are unbound.
  for (const auto& [name, channel] : ces::target_bindings()) ces::unbind_target(name);
  CHECK(ces::target_bindings().empty());
  CHECK_THROWS_WITH(GETTARGET(&xTarget),
                    Catch::Contains("'xTarget'") && Catch::Contains("(bound: none;"));
  bind_table1_targets(); // the program binds them
  GETTARGET(&xTarget);
  GETTARGET(&yTarget);
  GETTARGET(&thetaTarget);
  GETTARGET(&alphaTarget);
  GETTARGET(&targetLeft);
  GETTARGET(&targetRight);
  CHECK(xTarget == Approx(125));
  CHECK(yTarget == Approx(750));
  CHECK(thetaTarget == Approx(2.0));
  CHECK(alphaTarget == Approx(2.0));
  CHECK(targetLeft == 0);
  CHECK(targetRight == 0);
  sim.set_pose({1.25, 7.5, 4.0});
  GETTARGET(&alphaTarget);
  CHECK(alphaTarget == Approx(4.0 - pi)); // the wall orientation is modulo pi
  // An unbound name is an error that names it.
  double somethingElse = 0;
  CHECK_THROWS_AS(GETTARGET(&somethingElse), ces::error);
  CHECK_THROWS_WITH(GETTARGET(&somethingElse), Catch::Contains("'somethingElse'"));
  // A binding made by the program.
  ces::bind_target("somethingElse", ces::target_channel::y);
  GETTARGET(&somethingElse);
  CHECK(somethingElse == Approx(750));
  ces::unbind_target("somethingElse");
  CHECK_THROWS_AS(GETTARGET(&somethingElse), ces::error);
  CHECK(ces::target_name_from_expression("& ( xTarget )") == "xTarget");
  CHECK(ces::target_name_from_expression("(&yTarget)") == "yTarget");
  CHECK(ces::bound_channel("targetLeft") == ces::target_channel::gesture_left);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: GETODOM takes any struct with rotation and transl and GETSONAR any buffer") {
  ces::simulator& sim = install();
  struct {
    double rotation, transl;
  } odometryData{1, 1};
  GETODOM(&odometryData);
  CHECK(odometryData.rotation == 0);
  CHECK(odometryData.transl == 0);
  SETVEL(MAXTRANSVEL, 0);
  GETODOM(&odometryData);
  GETODOM(odometryData);
  CHECK(odometryData.transl > 0);
  double scan[24];
  GETSONAR(scan);
  std::vector<double> v(24);
  GETSONAR(v);
  std::array<double, 24> a;
  GETSONAR(a);
  std::vector<double> small(23);
  CHECK_THROWS_AS(GETSONAR(small), ces::error);
  double image[300];
  GETIMAGE(image);
  CHECK(sim.time() == Approx(2.0)); // each read waited for the next 0.5 s reading
  ces::set_robot(nullptr);
}

TEST_CASE("interface: SETVEL clamps to the robot's limits and refuses NaN") {
  ces::simulator& sim = install();
  SETVEL(1000, -100);
  sim.advance(3);
  CHECK(sim.true_velocity().x == Approx(sim.get_world().robot.max_trans_vel));
  CHECK(sim.true_velocity().y == Approx(-sim.get_world().robot.max_rot_vel));
  CHECK_THROWS_AS(SETVEL(std::nan(""), 0), ces::error);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: HORN brings a person who presses the button and GETBUTTON polls at a tick") {
  ces::simulator& sim = install();
  const auto& D = sim.get_world().dispatcher;
  std::vector<double> delays;
  for (int i = 0; i < 200; ++i) {
    const double t0 = sim.time();
    int polls = 0;
    for (HORN(); !GETBUTTON();) ++polls;
    const double delay = sim.time() - t0;
    CHECK(delay >= D.button_delay_min - 1e-9);
    CHECK(delay <= D.button_delay_max + sim.get_world().timing.tick + 1e-9);
    CHECK(polls + 1 == std::llround(delay / sim.get_world().timing.tick));
    delays.push_back(delay);
  }
  double mean = 0;
  for (double d : delays) mean += d / delays.size();
  const double sd = (D.button_delay_max - D.button_delay_min) / std::sqrt(12.0);
  CHECK(mean ==
        Approx((D.button_delay_min + D.button_delay_max) / 2).margin(5 * sd / std::sqrt(200.0)));
  // Honks away from the delivery points, with no mail, are at the wrong location.
  CHECK(sim.stats().wrong_location == 200);
  CHECK(sim.stats().deliveries_completed == 0);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: when the simulated time is used up every robot call throws ces::time_up") {
  bind_table1_targets();
  install(quiet_options(2.0));
  double scan[24];
  int scans = 0;
  try {
    for (;;) {
      GETSONAR(scan);
      ++scans;
    }
  } catch (const ces::time_up&) {
  }
  CHECK(scans == 5); // t = 0, 0.5, 1, 1.5, 2
  CHECK(ces::current_robot().time() == Approx(2.0));
  CHECK_THROWS_AS(SETVEL(0, 0), ces::time_up);
  CHECK_THROWS_AS(HORN(), ces::time_up);
  CHECK_THROWS_AS(GETBUTTON(), ces::time_up);
  double xTarget;
  CHECK_THROWS_AS(GETTARGET(&xTarget), ces::time_up);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: a program that never reads a sensor still sees time pass") {
  install(quiet_options(1.0));
  CHECK_THROWS_AS(
      [] {
        for (;;) SETVEL(10, 0);
      }(),
      ces::time_up);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: estimates reach the report through record_train and record_estimate") {
  bind_table1_targets();
  ces::simulator& sim = install();
  sim.set_pose({1.2, 7.5, 1.5});
  double xTarget, yTarget, alphaTarget;
  GETTARGET(&xTarget);
  ces::record_train(xTarget + 30, xTarget); // 0.3 m off
  GETTARGET(&yTarget);
  ces::record_train(yTarget - 40, yTarget); // 0.4 m off
  GETTARGET(&alphaTarget);
  ces::record_train(alphaTarget + pi - 0.1, alphaTarget); // 0.1 rad off, modulo pi
  ces::record_train(1.0, 12345.0);                        // no GETTARGET handed this out
  ces::record_estimate("theta", 1.5 + 2 * pi + 0.2);      // 0.2 rad off, modulo 2 pi
  const auto j = nlohmann::json::parse(sim.report_json());
  CHECK(j["position_rmse_m"].get<double>() == Approx(0.5));
  CHECK(j["alpha_rmse_rad"].get<double>() == Approx(0.1));
  CHECK(j["theta_rmse_rad"].get<double>() == Approx(0.2));
  CHECK(j["orientation_rmse_rad"].get<double>() == Approx(0.2)); // theta when the program has one
  CHECK(j["unattributed_train_calls"].get<long>() == 1);
  // The named form: the target's variable name picks the channel.
  ces::record_train(xTarget, xTarget, "xTarget");
  CHECK(sim.stats().n_x == 2);
  CHECK_THROWS_AS(ces::record_estimate("nonsense", 1), ces::error);
  ces::set_robot(nullptr);
  // Without a robot nothing is recorded and nothing fails.
  ces::record_train(1, 2);
}

TEST_CASE("interface: distributions reduce to the channel's natural point estimate") {
  bind_table1_targets();
  // alpha's samples straddle the wrap-around: the circular mean (period pi) is near 0, not pi/2.
  const double alpha[] = {0.05, 0.1, M_PI - 0.05, M_PI - 0.1};
  CHECK(std::remainder(ces::point_estimate(ces::target_channel::alpha, alpha, {}), M_PI) ==
        Approx(0).margin(1e-12));
  const double theta[] = {0.1, 2 * M_PI - 0.1}, w[] = {0.75, 0.25};
  const double t = ces::point_estimate(ces::target_channel::theta, theta, w);
  CHECK(t > 0);
  CHECK(t < 0.1);
  const double x[] = {100, 200}, wx[] = {0.25, 0.75};
  CHECK(ces::point_estimate(ces::target_channel::x, x, wx) == Approx(175));
  const double none[] = {1.0, 2.0}, bad[] = {1.0};
  CHECK_THROWS_AS(ces::point_estimate(ces::target_channel::x, none, bad), ces::error);
  // Through record_train: the target picks the channel.
  ces::simulator& sim = install();
  sim.set_pose({1.2, 7.5, 0.02}); // alpha = 0.02
  double alphaTarget;
  GETTARGET(&alphaTarget);
  ces::record_train(alpha, {}, alphaTarget);
  CHECK(sim.stats().n_alpha == 1);
  CHECK(std::sqrt(sim.stats().sq_alpha) == Approx(0.02).margin(1e-9));
  // The learning runtime's form: a bound label picks the channel, anything else matches by value.
  double xTarget;
  GETTARGET(&xTarget);
  const double xs[] = {xTarget + 50}, one[] = {1.0};
  ces::record_train(xs, one, xTarget, "mail.ces:128");
  CHECK(sim.stats().n_x == 1);
  ces::record_train(xs, one, xTarget, "xTarget");
  CHECK(sim.stats().n_x == 2);
  ces::record_train(xs, one, -1.0, "nowhere"); // neither bound nor handed out
  CHECK(sim.stats().unattributed_train == 1);
  ces::set_robot(nullptr);
}

TEST_CASE("interface: gesture errors are counted per image with a person") {
  bind_table1_targets();
  ces::sim_options o = quiet_options();
  o.dispatcher = true;
  ces::simulator& sim = install(o);
  double image[300];
  int targetLeft, targetRight;
  long expected_errors = 0, examples = 0;
  for (int i = 0; i < 400; ++i) {
    GETIMAGE(image);
    GETTARGET(&targetLeft);
    GETTARGET(&targetRight);
    const bool wrong = i % 4 == 0; // a classifier that gets every fourth image wrong
    ces::record_train(wrong ? 1.0 - targetLeft : 0.9 * targetLeft, targetLeft);
    ces::record_train(0.8 * targetRight + 0.1, targetRight);
    expected_errors += wrong;
    ++examples;
  }
  const auto j = nlohmann::json::parse(sim.report_json());
  CHECK(j["gesture_test_examples"].get<long>() == examples - 1); // the last image is still open
  sim.finish();
  const auto k = nlohmann::json::parse(sim.report_json());
  CHECK(k["gesture_test_examples"].get<long>() == examples);
  CHECK(k["gesture_error_rate"].get<double>() == Approx(double(expected_errors) / examples));
  ces::set_robot(nullptr);
}

TEST_CASE("interface: --report has spec §6's keys and --trace has one JSON line per scan") {
  bind_table1_targets();
  const std::string report = temp_path("keys_report.json"), trace = temp_path("keys_trace.jsonl");
  ces::sim_options o = quiet_options(30);
  o.report_path = report;
  o.trace_path = trace;
  o.people = true;
  install(o);
  const int status = ces::run_robot_program([] {
    double scan[24], xTarget;
    SETVEL(20, 0.1);
    for (;;) {
      GETSONAR(scan);
      GETTARGET(&xTarget);
      ces::record_train(xTarget + 10, xTarget);
      const double samples[3] = {1, 2, 3};
      ces::trace_values("xSamples", samples);
    }
    return 0;
  });
  CHECK(status == 0);
  CHECK_FALSE(ces::has_robot());
  const auto j = nlohmann::json::parse(read_text(report));
  for (const char* key :
       {"sim_seconds", "wall_seconds", "deliveries_requested", "deliveries_completed",
        "wrong_location", "collisions", "position_rmse_m", "delivery_error_max_m",
        "orientation_rmse_rad", "gesture_test_examples", "gesture_error_rate"}) {
    INFO(key);
    REQUIRE(j.contains(key));
    const bool no_samples = std::string(key) == "delivery_error_max_m" ||
                            std::string(key) == "orientation_rmse_rad" ||
                            std::string(key) == "gesture_error_rate";
    if (no_samples)
      CHECK(j[key].is_null()); // nothing to measure in this run: null, never a made-up number
    else
      CHECK(j[key].is_number());
  }
  CHECK(j["sim_seconds"].get<double>() == Approx(30));
  CHECK(j["position_rmse_m"].get<double>() == Approx(0.1));
  // No temporary files are left beside the outputs.
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(report).parent_path()))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  std::istringstream lines(read_text(trace));
  std::string line;
  int n = 0;
  REQUIRE(std::getline(lines, line)); // the header (docs/trace-format.md)
  CHECK(nlohmann::json::parse(line)["format"] == "ces-trace");
  while (std::getline(lines, line)) {
    const auto t = nlohmann::json::parse(line);
    if (t.contains("end")) {
      CHECK(t["cycles"] == n);
      break;
    }
    CHECK(t["cycle"] == n);
    CHECK(t["t"].get<double>() == Approx(0.5 * n));
    CHECK(t["sonar"].size() == 24);
    CHECK(t["pose"].size() == 3);
    CHECK(t["odom_pose"].size() == 3);
    CHECK(t["odom"].size() == 2);
    CHECK(t["targets"]["xTarget"].get<double>() == Approx(t["pose"][0].get<double>()).margin(0.01));
    CHECK(t["estimates"]["x"][0].get<double>() ==
          Approx(t["estimates"]["x"][1].get<double>() + 10));
    CHECK(t["values"]["xSamples"].size() == 3);
    ++n;
  }
  CHECK(n == 61); // scans at t = 0, 0.5, ..., 30
}

TEST_CASE("interface: the trace is put in place at the end and an unwritable one fails at once") {
  namespace fs = std::filesystem;
  const fs::path dir = temp_path("trace_atomic");
  fs::create_directories(dir);
  const fs::path trace = dir / "run.jsonl";
  std::ofstream(trace) << "the previous run's trace\n";
  auto leftovers = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path() != trace;
    return n;
  };
  ces::sim_options o = quiet_options(5);
  o.trace_path = trace.string();
  {
    ces::simulator sim(ces::default_world(), o);
    sim.advance(2);
    CHECK(read_text(trace.string()) == "the previous run's trace\n"); // the old file, untouched
    CHECK(leftovers() == 1);                                          // the temporary beside it
  } // dropped without finish(): the temporary goes, the old trace stays
  CHECK(read_text(trace.string()) == "the previous run's trace\n");
  CHECK(leftovers() == 0);
  {
    ces::simulator sim(ces::default_world(), o);
    sim.advance(2);
    sim.finish();
  }
  CHECK(leftovers() == 0);
  std::istringstream lines(read_text(trace.string()));
  std::string line;
  int n = 0;
  REQUIRE(std::getline(lines, line)); // the header
  while (std::getline(lines, line) && line.find("\"end\"") == std::string::npos)
    CHECK(nlohmann::json::parse(line)["scan"].get<int>() == n++);
  CHECK(line == "{\"end\":true,\"cycles\":5}");
  CHECK(n == 5); // scans at t = 0, 0.5, ..., 2
  o.trace_path = (dir / "no-such-dir" / "run.jsonl").string();
  CHECK_THROWS_WITH(ces::simulator(ces::default_world(), o),
                    Catch::Contains("cannot write the trace file '" + o.trace_path + "'") &&
                        Catch::Contains("No such file or directory"));
}

TEST_CASE(
    "interface: the same seed gives the same run and the program's random stream is untouched") {
  auto run = [](std::uint64_t seed) {
    ces::sim_options o = quiet_options(120);
    o.seed = seed;
    o.people = true;
    o.dispatcher = true;
    ces::simulator& sim = install(o);
    std::vector<double> seen;
    try {
      double scan[24], image[300];
      SETVEL(30, 0.2);
      for (int i = 0;; ++i) {
        GETSONAR(scan);
        GETIMAGE(image);
        seen.insert(seen.end(), scan, scan + 24);
        seen.push_back(image[17]);
        if (i % 20 == 0) HORN();
        if (i % 7 == 0) SETVEL(30, -0.2);
        if (i % 11 == 0) SETVEL(30, 0.3);
        (void)GETBUTTON();
      }
    } catch (const ces::time_up&) {
    }
    sim.finish();
    auto report = deterministic_part(nlohmann::json::parse(sim.report_json()));
    ces::set_robot(nullptr);
    return std::make_pair(report, seen);
  };
  ces::seed(99);
  const double before = ces::detail::uniform01();
  ces::seed(99);
  const auto a = run(5);
  const double after = ces::detail::uniform01();
  CHECK(before == after);
  const auto b = run(5);
  const auto c = run(6);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
  CHECK(a.first != c.first);
  CHECK(a.second != c.second);
}

TEST_CASE("interface: an exception from the program still writes the report, then propagates") {
  const std::string report = temp_path("error_report.json");
  std::filesystem::remove(report);
  ces::sim_options o = quiet_options(100);
  o.report_path = report;
  install(o);
  CHECK_THROWS_AS(ces::run_robot_program([]() -> int {
                    double scan[24];
                    GETSONAR(scan);
                    throw ces::error("the program failed");
                  }),
                  ces::error);
  CHECK(std::filesystem::exists(report));
  CHECK_FALSE(ces::has_robot());
}

TEST_CASE("interface: finish_run without a robot writes an empty run's report and trace") {
  const std::string report = temp_path("empty_report.json"), trace = temp_path("empty_trace.jsonl");
  std::ofstream(trace) << "the previous run's trace\n";
  ces::set_robot(nullptr);
  ces::default_sim_options().report_path = report;
  ces::default_sim_options().trace_path = trace;
  ces::finish_run();
  ces::default_sim_options() = {};
  const auto j = nlohmann::json::parse(read_text(report));
  CHECK(j["sim_seconds"].get<double>() == 0);
  CHECK(j["collisions"].get<long>() == 0);
  CHECK(read_text(trace).empty()); // no cycle ran (no ROS master, say)
}

TEST_CASE("interface: a hold-guided run keeps the robot at home while the dispatcher asks") {
  ces::sim_options o = quiet_options();
  o.guide = ces::sim_options::guide_mode::hold;
  o.dispatcher = true;
  ces::simulator& sim = install(o);
  const ces::pose2 start = sim.true_pose();
  std::array<double, 24> scan{};
  std::array<double, 300> image{};
  int shown = 0;
  for (int k = 0; k < 240; ++k) { // 120 s: the program commands full speed, the operator holds
    GETSONAR(scan.data());
    GETIMAGE(image.data());
    SETVEL(MAXTRANSVEL, MAXROTVEL);
    shown += sim.visible_gesture() > 0;
  }
  const ces::pose2 now = sim.true_pose();
  CHECK(now.x == start.x);
  CHECK(now.y == start.y);
  CHECK(now.theta == start.theta);
  // Requests are held 20 s after 3-6 s without an arm: most frames show one.
  CHECK(shown > 240 / 2);
  ces::set_robot(nullptr);
}

namespace {
// A guided run of `seconds` (the operator's first 600 s are the gesture session at home, then it
// drives the requested trips): the heading sectors (eighths of the circle) the robot faced and
// the range of x it covered while in the corridor between 3 and 9 m, clear of home and A.
struct guided_route {
  std::array<bool, 8> sectors{};
  double x_min = 1e9, x_max = -1e9;
  double clearance_min = 1e9; // m, between the base and the nearest wall or person, anywhere
  long collisions = 0;
};
guided_route drive_guided(ces::sim_options o, double seconds) {
  o.guide = ces::sim_options::guide_mode::on;
  o.dispatcher = true;
  ces::simulator& sim = install(o);
  guided_route r;
  std::array<double, 24> scan{};
  std::array<double, 300> image{};
  for (int k = 0; k < int(seconds * 2); ++k) {
    GETSONAR(scan.data());
    GETIMAGE(image.data());
    const ces::pose2 p = sim.true_pose();
    if (p.y > 3.0 && p.y < 9.0) {
      const double t = std::fmod(std::fmod(p.theta, 2 * M_PI) + 2 * M_PI, 2 * M_PI);
      r.sectors[std::min(7, int(t / (M_PI / 4)))] = true;
      r.x_min = std::min(r.x_min, p.x);
      r.x_max = std::max(r.x_max, p.x);
    }
    r.clearance_min = std::min(r.clearance_min, sim.clearance());
  }
  r.collisions = sim.stats().collisions;
  ces::set_robot(nullptr);
  return r;
}
int count(const std::array<bool, 8>& s) {
  return int(std::count(s.begin(), s.end(), true));
}
} // namespace

TEST_CASE("interface: the guided operator turns the robot around every guide_turn_every metres") {
  const guided_route plain = drive_guided(quiet_options(), 760);
  ces::sim_options o = quiet_options();
  o.guide_turn_every = 3.0;
  const guided_route turning = drive_guided(o, 760);
  // Weaving along the corridor the robot faces within about 0.5 rad of the axis: at most the
  // two sectors either side of pi/2 (and of 3 pi/2 on the way back); turning, every sector.
  CHECK(count(plain.sectors) <= 4);
  CHECK(count(turning.sectors) == 8);
}

TEST_CASE(
    "interface: the guided operator weaves guide_weave metres either side of the goal's line") {
  const guided_route plain = drive_guided(quiet_options(), 700);
  ces::sim_options o = quiet_options();
  o.guide_weave = 0.6;
  const guided_route wide = drive_guided(o, 700);
  // The operator aims 1.5 m ahead at a point 0.45 m (default) or 0.6 m either side of the line
  // (both clear of the walls of the 2.4 m corridor); the path it drives swings about half as
  // far, in proportion to the aim (0.6 / 0.45 = 1.33).
  INFO("plain " << plain.x_min << ".." << plain.x_max << ", wide " << wide.x_min << ".."
                << wide.x_max);
  const double plain_range = plain.x_max - plain.x_min, wide_range = wide.x_max - wide.x_min;
  CHECK(plain_range > 0.3);
  CHECK(plain_range < 0.6);
  CHECK(wide_range > 1.2 * plain_range);
  CHECK(wide_range < 1.5 * plain_range);
}

TEST_CASE("interface: the guided operator's widest weave keeps the robot clear of the walls") {
  ces::sim_options o = quiet_options();
  o.guide_weave = 1.5; // 1.5 m either side of x = 1.2 m in a 2.4 m corridor: past both walls
  const guided_route r = drive_guided(o, 760);
  INFO("x " << r.x_min << ".." << r.x_max << ", closest " << r.clearance_min);
  // The aim stays where the base would stand 5 cm clear of the walls; the path swings less
  // than the aim, so it stays clear by more than 10 cm (about 29 cm on this route).
  CHECK(r.collisions == 0);
  CHECK(r.clearance_min > 0.1);
  CHECK(r.x_max - r.x_min > 1.1); // most of the free stretch (1.78 m: 2.4 less 2 x 0.31)
}

TEST_CASE(
    "interface: the guided operator's options are checked, from sim_options and the environment") {
  ces::sim_options o = quiet_options();
  o.guide_weave = 2.0;
  CHECK_THROWS_WITH(ces::simulator(ces::default_world(), o),
                    Catch::Contains("weave 2 m is outside"));
  o = quiet_options();
  o.guide_turn_every = 0.5;
  CHECK_THROWS_WITH(ces::simulator(ces::default_world(), o),
                    Catch::Contains("neither 0 (off) nor at least 1 m"));
  ::setenv("CES_GUIDE_TURN_EVERY", "five", 1);
  CHECK_THROWS_WITH(ces::simulator(ces::default_world(), quiet_options()),
                    Catch::Contains("CES_GUIDE_TURN_EVERY='five' is not a number"));
  ::setenv("CES_GUIDE_TURN_EVERY", "4", 1);
  CHECK_NOTHROW(ces::simulator(ces::default_world(), quiet_options()));
  ::unsetenv("CES_GUIDE_TURN_EVERY");
}
