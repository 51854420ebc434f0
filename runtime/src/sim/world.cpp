// World descriptions: JSON in, ces::world out, every key checked (see docs/simulator.md).
#include <ces/error.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <exception>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace ces {

std::string_view default_world_json_text(); // generated from share/ces/worlds/corridor.json

namespace {

using json = nlohmann::json;

// Reads the keys of one JSON object, each at most once, and refuses keys nobody read.
class object_reader {
public:
  object_reader(const json& j, std::string path, std::string_view origin)
      : j_(j), path_(std::move(path)), origin_(origin) {
    if (!j_.is_object()) fail(path_, "must be an object");
  }
  ~object_reader() noexcept(false) {
    if (std::uncaught_exceptions()) return;
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key()) && it.key() != "comment")
        fail(key_path(it.key()), "is not a known key");
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw error(fmt::format("{}: '{}' {}", origin_, where, what));
  }
  std::string key_path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  const json* find(const std::string& k) {
    seen_.insert(k);
    auto it = j_.find(k);
    return it == j_.end() ? nullptr : &*it;
  }
  const json& need(const std::string& k) {
    const json* v = find(k);
    if (!v) fail(key_path(k), "is missing");
    return *v;
  }
  double number(const json& v, const std::string& k) const {
    if (!v.is_number()) fail(key_path(k), "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key_path(k), "must be finite");
    return d;
  }
  // Optional number with bounds [lo, hi].
  void opt(const std::string& k, double& out, double lo, double hi) {
    if (const json* v = find(k)) out = number(*v, k);
    if (!(out >= lo && out <= hi))
      fail(key_path(k), fmt::format("is {}, must be in [{}, {}]", out, lo, hi));
  }
  void opt_positive(const std::string& k, double& out) {
    if (const json* v = find(k)) out = number(*v, k);
    if (!(out > 0)) fail(key_path(k), fmt::format("is {}, must be > 0", out));
  }
  void opt_int(const std::string& k, int& out, int lo, int hi) {
    if (const json* v = find(k)) {
      if (!v->is_number_integer()) fail(key_path(k), "must be a whole number");
      out = v->get<int>();
    }
    if (out < lo || out > hi)
      fail(key_path(k), fmt::format("is {}, must be in [{}, {}]", out, lo, hi));
  }
  vec2 point(const json& v, const std::string& k) const {
    if (v.is_array()) {
      if (v.size() != 2) fail(key_path(k), "must be [x, y]");
      return {number(v[0], k), number(v[1], k)};
    }
    object_reader r(v, key_path(k), origin_);
    return {r.number(r.need("x"), "x"), r.number(r.need("y"), "y")};
  }
  const std::string& path() const { return path_; }
  std::string_view origin() const { return origin_; }

private:
  const json& j_;
  std::string path_;
  std::string_view origin_;
  std::set<std::string> seen_;
};

world parse(const json& root, std::string_view origin) {
  world w;
  object_reader r(root, "", origin);
  if (const json* n = r.find("name")) {
    if (!n->is_string()) r.fail("name", "must be a string");
    w.name = n->get<std::string>();
  }
  const json& walls = r.need("walls");
  if (!walls.is_array() || walls.empty()) r.fail("walls", "must be a non-empty array of polylines");
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const std::string k = fmt::format("walls[{}]", i);
    if (!walls[i].is_array() || walls[i].size() < 2)
      r.fail(k, "must be a polyline of at least two [x, y] points");
    std::vector<vec2> line;
    for (std::size_t j = 0; j < walls[i].size(); ++j)
      line.push_back(r.point(walls[i][j], fmt::format("{}[{}]", k, j)));
    for (std::size_t j = 1; j < line.size(); ++j)
      if (std::hypot(line[j].x - line[j - 1].x, line[j].y - line[j - 1].y) < 1e-6)
        r.fail(fmt::format("{}[{}]", k, j), "repeats the previous point");
    w.walls.push_back(std::move(line));
  }
  {
    object_reader h(r.need("home"), "home", origin);
    w.home.x = h.number(h.need("x"), "x");
    w.home.y = h.number(h.need("y"), "y");
    w.home.theta = h.number(h.need("theta"), "theta");
  }
  w.a = r.point(r.need("a"), "a");
  w.b = r.point(r.need("b"), "b");
  r.opt_positive("home_radius", w.home_radius);
  r.opt_positive("accept_radius", w.accept_radius);
  r.opt("start_jitter_xy", w.start_jitter_xy, 0, 1);
  r.opt("start_jitter_theta", w.start_jitter_theta, 0, 3.2);

  if (const json* t = r.find("timing")) {
    object_reader s(*t, "timing", origin);
    s.opt("tick", w.timing.tick, 1e-4, 1.0);
    s.opt("scan_period", w.timing.scan_period, 1e-3, 10.0);
  }
  const double ratio = w.timing.scan_period / w.timing.tick;
  if (std::fabs(ratio - std::round(ratio)) > 1e-6 || std::round(ratio) < 1)
    r.fail("timing.scan_period", fmt::format("({}) must be a whole multiple of timing.tick ({})",
                                             w.timing.scan_period, w.timing.tick));
  if (const json* t = r.find("robot")) {
    object_reader s(*t, "robot", origin);
    s.opt("radius", w.robot.radius, 0.01, 5);
    s.opt_positive("max_trans_vel", w.robot.max_trans_vel);
    s.opt_positive("max_rot_vel", w.robot.max_rot_vel);
    s.opt_positive("max_trans_acc", w.robot.max_trans_acc);
    s.opt_positive("max_rot_acc", w.robot.max_rot_acc);
  }
  if (const json* t = r.find("sonar")) {
    object_reader s(*t, "sonar", origin);
    auto& p = w.sonar;
    s.opt("ring_radius", p.ring_radius, 0, 5);
    s.opt("min_range", p.min_range, 0, 100);
    s.opt_positive("max_range", p.max_range);
    s.opt("half_cone_deg", p.half_cone_deg, 0, 89);
    s.opt_int("rays", p.rays, 1, 101);
    s.opt("max_incidence_deg", p.max_incidence_deg, 0, 90);
    s.opt("person_max_incidence_deg", p.person_max_incidence_deg, 0, 90);
    s.opt("corner_radius", p.corner_radius, 0, 1);
    s.opt("z_short", p.z_short, 0, 1);
    s.opt("z_max", p.z_max, 0, 1);
    s.opt("z_rand", p.z_rand, 0, 1);
    s.opt_positive("lambda_short", p.lambda_short);
    s.opt("sigma_hit_const", p.sigma_hit_const, 0, 10);
    s.opt("sigma_hit_prop", p.sigma_hit_prop, 0, 1);
    if (p.z_short + p.z_max + p.z_rand > 1)
      s.fail("sonar", "z_short + z_max + z_rand must not exceed 1");
  }
  if (w.sonar.min_range >= w.sonar.max_range)
    r.fail("sonar.min_range", "must be below sonar.max_range");
  if (const json* t = r.find("odometry")) {
    object_reader s(*t, "odometry", origin);
    auto& p = w.odometry;
    s.opt("alpha1", p.alpha1, 0, 10);
    s.opt("alpha2", p.alpha2, 0, 10);
    s.opt("alpha3", p.alpha3, 0, 10);
    s.opt("alpha4", p.alpha4, 0, 10);
    s.opt("trans_bias", p.trans_bias, 0, 0.5);
    s.opt("rot_bias", p.rot_bias, 0, 0.5);
    s.opt("drift", p.drift, 0, 1);
  }
  if (const json* t = r.find("people")) {
    object_reader s(*t, "people", origin);
    auto& p = w.people;
    s.opt("mean_interval", p.mean_interval, -1, 1e9);
    s.opt_int("max_count", p.max_count, 0, 1000);
    s.opt("radius", p.radius, 0.01, 2);
    s.opt("speed_min", p.speed_min, 0.01, 20);
    s.opt("speed_max", p.speed_max, p.speed_min, 20);
    s.opt("x_min", p.x_min, -1e6, 1e6);
    s.opt("x_max", p.x_max, p.x_min, 1e6);
    s.opt("y_min", p.y_min, -1e6, 1e6);
    s.opt("y_max", p.y_max, p.y_min, 1e6);
    s.opt("look_ahead", p.look_ahead, 0, 100);
    s.opt("side_speed", p.side_speed, 0, 20);
    s.opt("clearance", p.clearance, 0, 5);
    s.opt("give_up", p.give_up, 0, 1e9);
  }
  if (const json* t = r.find("dispatcher")) {
    object_reader s(*t, "dispatcher", origin);
    auto& p = w.dispatcher;
    s.opt("idle_min", p.idle_min, 0, 1e6);
    s.opt("idle_max", p.idle_max, p.idle_min, 1e6);
    s.opt_positive("hold_max", p.hold_max);
    s.opt("grace", p.grace, 0, 1e6);
    s.opt("button_delay_min", p.button_delay_min, 0, 1e6);
    s.opt("button_delay_max", p.button_delay_max, p.button_delay_min, 1e6);
  }
  if (const json* t = r.find("camera")) {
    object_reader s(*t, "camera", origin);
    auto& p = w.camera;
    s.opt("noise", p.noise, 0, 1);
    s.opt("background_min", p.background_min, 0, 1);
    s.opt("background_max", p.background_max, p.background_min, 1);
    s.opt("contrast_min", p.contrast_min, 0, 1);
    s.opt("contrast_max", p.contrast_max, p.contrast_min, 1);
    s.opt("gradient", p.gradient, 0, 1);
    s.opt("shift", p.shift, 0, 8);
    s.opt("scale_min", p.scale_min, 0.3, 2);
    s.opt("scale_max", p.scale_max, p.scale_min, 2);
  }
  return w;
}

} // namespace

robot_constants world::constants() const {
  robot_constants c;
  c.xhome = home.x * 100;
  c.yhome = home.y * 100;
  c.xa = a.x * 100;
  c.ya = a.y * 100;
  c.xb = b.x * 100;
  c.yb = b.y * 100;
  c.max_trans_vel = robot.max_trans_vel * 100;
  c.max_rot_vel = robot.max_rot_vel;
  return c;
}

world parse_world(std::string_view text, std::string_view origin) {
  json root;
  try {
    root = json::parse(text.begin(), text.end(), nullptr, true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    throw error(fmt::format("{}: not valid JSON: {}", origin, e.what()));
  }
  return parse(root, origin);
}

world load_world(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw error(fmt::format("cannot open the world file '{}'", path));
  std::ostringstream s;
  s << in.rdbuf();
  return parse_world(s.str(), path);
}

std::string_view default_world_json() {
  return default_world_json_text();
}

const world& default_world() {
  // Parsed once: the built-in text never changes.
  static const world w = parse_world(default_world_json_text(), "built-in corridor world");
  return w;
}

} // namespace ces
