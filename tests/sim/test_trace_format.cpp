// The trace's format v1 (docs/trace-format.md): the header, the cycle lines' watched summaries
// and events, the closing line; the summaries' subsample; marking changes nothing in the run.
#include "support.hpp"

#include <ces/ces.hpp>
#include <ces/program.hpp>

#include <sstream>
#include <vector>

using namespace sim_test;

namespace {

ces::simulator& install_sim(ces::sim_options o) {
  auto s = std::make_unique<ces::simulator>(ces::default_world(), std::move(o));
  ces::simulator& ref = *s;
  ces::set_robot(std::move(s));
  return ref;
}

std::vector<nlohmann::json> lines_of(const std::string& path) {
  std::istringstream in(read_text(path));
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

// A loop that draws one prob<double> a cycle and traces what the program itself computes from
// it, watched or not.
std::vector<nlohmann::json> run(bool watched, const std::string& name) {
  ces::seed(11);
  ces::sim_options o = quiet_options(5);
  o.trace_path = temp_path(name);
  o.program_name = "trace_test";
  install_sim(o);
  ces::run_robot_program([watched] {
    double scan[24];
    ces::prob<double> p = 0.0;
    ces::prob<int> k = 3;
    if (watched) {
      ces::watch("p", p);
      ces::watch("k", k);
    }
    for (;;) {
      GETSONAR(scan);
      p = ces::NORMAL1D(scan[0], 4.0);
      k = ces::UNIFORMINT(0, 2);
      const double own[3] = {ces::mean(p), ces::stddev(p), ces::sample(p)};
      ces::trace_values("own", own);
    }
    return 0;
  });
  return lines_of(o.trace_path);
}

} // namespace

TEST_CASE("trace v1: the header, one line per cycle with the watched summaries, the end line") {
  const auto lines = run(true, "v1_watched.jsonl");
  REQUIRE(lines.size() == 11 + 2); // header, scans at t = 0, 0.5, ..., 5, end
  const auto& h = lines.front();
  CHECK(h["format"] == "ces-trace");
  CHECK(h["version"] == 1);
  CHECK(h["program"] == "trace_test");
  CHECK(h["robot"] == "sim");
  CHECK(h["seed"] == 1); // quiet_options' simulator seed
  CHECK(h["world"]["walls"].size() == ces::default_world().walls.size());
  CHECK(h["world"]["a"][1].get<double>() == Approx(ces::default_world().a.y * 100));
  CHECK(lines.back() == nlohmann::json({{"end", true}, {"cycles", 11}}));
  const std::size_t n = ces::config().samples;
  for (std::size_t c = 1; c + 1 < lines.size(); ++c) {
    const auto& l = lines[c];
    INFO("cycle " << c - 1);
    CHECK(l["cycle"] == c - 1);
    if (c + 2 == lines.size()) { // closed after the program returned: no watched variable
      CHECK(l["probs"].empty());
      continue;
    }
    const auto& p = l["probs"]["p"];
    CHECK(p["kind"] == "double");
    CHECK(p["n"] == n);
    // The summary is the program's own mean and sd of the same distribution (exact).
    CHECK(p["mean"].get<double>() == Approx(l["values"]["own"][0].get<double>()).epsilon(1e-12));
    CHECK(p["sd"].get<double>() == Approx(l["values"]["own"][1].get<double>()).epsilon(1e-12));
    CHECK(p["ess"].get<double>() == Approx(double(n))); // equal weights
    CHECK(p["samples"].size() == 64);                   // 64 distinct samples out of 1000
    double total = 0;
    for (const auto& w : p["weights"]) total += w.get<double>();
    CHECK(total == Approx(1.0));
    const auto& k = l["probs"]["k"];
    CHECK(k["kind"] == "int");
    if (c > 1) { // cycle 0's k is the point mass 3
      CHECK(k["samples"].size() <= 3);
      for (const auto& v : k["samples"]) CHECK((v == 0 || v == 1 || v == 2));
    }
    CHECK(l["losses"].empty()); // not trained
  }
}

TEST_CASE("trace v1: watching draws nothing and changes nothing") {
  const auto with = run(true, "v1_with.jsonl"), without = run(false, "v1_without.jsonl");
  REQUIRE(with.size() == without.size());
  for (std::size_t c = 1; c + 1 < with.size(); ++c) {
    INFO("cycle " << c - 1);
    CHECK(with[c]["values"] == without[c]["values"]); // the program's own draws, bit for bit
    CHECK(with[c]["sonar"] == without[c]["sonar"]);
    CHECK(without[c]["probs"].empty());
  }
}

TEST_CASE("trace v1: the subsample is systematic by weight, repeated picks merged") {
  ces::detail::watch_values v;
  v.values = {0, 1, 2, 3};
  v.weights = {0.5, 0.25, 0.25, 0.0};
  v.n = 4;
  const auto s = ces::detail::summarise("v", ces::detail::watch_kind::real, v, 4);
  // Picks at 0.125, 0.375 (sample 0), 0.625 (sample 1), 0.875 (sample 2).
  CHECK(s.samples == std::vector<double>{0, 1, 2});
  CHECK(s.weights == std::vector<double>{0.5, 0.25, 0.25});
  CHECK(s.mean[0] == Approx(0.75));
  CHECK(s.sd[0] == Approx(std::sqrt(0.5 * 0.5625 + 0.25 * 0.0625 + 0.25 * 1.5625)));
  CHECK(s.ess == Approx(1.0 / (0.25 + 0.0625 + 0.0625)));
  // A vector: per-component mean, each pick dim numbers.
  ces::detail::watch_values u;
  u.values = {1, 10, 3, 30};
  u.n = 2;
  u.dim = 2;
  const auto t = ces::detail::summarise("u", ces::detail::watch_kind::vector, u, 64);
  CHECK(t.mean == std::vector<double>{2, 20});
  CHECK(t.samples == std::vector<double>{1, 10, 3, 30});
}

TEST_CASE("trace v1: a watched pose has three components and a circular heading") {
  // Two poses whose headings straddle +-pi: the mean heading is pi, not 0, and the spread is the
  // wrapped deviations' (0.0416 rad each way), as ces::mean of the prob<pose2d> says.
  const double a = M_PI - 0.0416;
  ces::prob<ces::pose2d> p =
      ces::prob<ces::pose2d>::from_samples({{1, 2, a}, {3, 6, -a}}, std::vector<double>{0.5, 0.5});
  ces::watch("pose", p);
  const auto all = ces::detail::summarise_watched();
  ces::unwatch("pose");
  REQUIRE(all.size() == 1);
  const auto& s = all[0];
  CHECK(s.kind == ces::detail::watch_kind::pose);
  CHECK(s.dim == 3);
  CHECK(s.mean[0] == Approx(2));
  CHECK(s.mean[1] == Approx(4));
  CHECK(std::abs(s.mean[2]) == Approx(M_PI));
  CHECK(std::abs(std::remainder(s.mean[2] - ces::mean(p).theta, 2 * M_PI)) < 1e-12);
  CHECK(s.sd[0] == Approx(1));
  CHECK(s.sd[2] == Approx(0.0416));
  CHECK(s.samples == std::vector<double>{1, 2, a, 3, 6, -a});
}

TEST_CASE("trace v1: unwatch ends a mark, finish_run ends them all") {
  ces::prob<double> a = 1.0, b = 2.0;
  ces::watch("a", a);
  ces::watch("b", b);
  CHECK(ces::detail::summarise_watched().size() == 2);
  ces::unwatch("a");
  const auto left = ces::detail::summarise_watched();
  REQUIRE(left.size() == 1);
  CHECK(left[0].name == "b");
  CHECK(left[0].mean[0] == 2.0);
  ces::finish_run();
  CHECK(ces::detail::summarise_watched().empty());
}
