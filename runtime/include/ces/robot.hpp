// The robot interface of spec §6: the paper's capital names over an abstract robot.
//
//   GETSONAR(scan)      24 sonar ranges in centimetres, measured from each transducer on the
//                       ring; sonar k looks at the robot-relative angle -15k degrees (clockwise,
//                       sonar 0 straight ahead). Waits for the next scan in simulated time.
//   GETODOM(&o)         o.rotation (radians, counter-clockwise positive) and o.transl
//                       (centimetres, forward positive) since the previous GETODOM. Any struct
//                       with those two fields works (Table 1 uses an anonymous one).
//   GETIMAGE(image)     300 pixels, a 20 x 15 grey image in row-major order (row 0 at the top),
//                       values in [0, 1].
//   SETVEL(trans, rot)  translational (cm/s, forward positive) and rotational (rad/s,
//                       counter-clockwise = left positive) velocity. Clamped to the robot's
//                       limits; takes no simulated time.
//   HORN()              honk: a person comes and presses the button after a while.
//   GETBUTTON()         polls the button at a short tick (waits one tick): true once per press.
//   GETTARGET(&v)       the teacher's target for v, looked up by v's NAME in the binding table
//                       (see bind_target below); an unbound name throws ces::error naming it.
//   XHOME YHOME XA YA XB YB   home and the two delivery points, in centimetres, in the world
//                       frame Table 1 assumes: x across the corridor, y along it.
//   MAXTRANSVEL (cm/s) MAXROTVEL (rad/s)   the robot's velocity limits.
//
// Units are the paper's: centimetres for lengths (so x += transl * cos(theta) stays in one
// unit), radians for angles, seconds for time. The heading theta is measured
// counter-clockwise from the world's x axis, so Table 1's sonar int(theta / pi * 12) looks
// along +x.
//
// The names talk to ces::current_robot(): the 24-sonar corridor simulator (ces/sim.hpp), or
// the ROS backend (ces/ros.hpp, `--robot ros`), unless a program installs another robot with
// ces::set_robot() (a real driver implements ces::robot).
// When a simulated-time limit is used up, every robot call throws ces::time_up, which the
// program wrapper catches to end the run cleanly (it is not a ces::error, so a program's
// `catch (const ces::error&)` does not swallow it).
//
// Define CES_NO_ROBOT_MACROS before including this header to get the functions without the
// capital macros (GETTARGET and the constants are macros; the other capital names are inline
// functions in the global namespace).
#pragma once

#include <ces/error.hpp>

#include <cstddef>
#include <exception>
#include <iterator>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ces {

inline constexpr std::size_t sonar_count = 24;
inline constexpr std::size_t image_width = 20;
inline constexpr std::size_t image_height = 15;
inline constexpr std::size_t image_pixels = image_width * image_height;

// Thrown by every robot call once the simulated-time limit (--time) is used up.
class time_up : public std::exception {
public:
  const char* what() const noexcept override { return "the simulated time is used up"; }
};

// Thrown by a robot backend when the robot fails the program: no connection, a sensor that
// stops publishing, a reading that cannot be used (docs/ros.md, "Faults"). The robot has been
// stopped. The program wrapper still writes the report and the trace, and in training mode
// saves the weights learnt so far, then ends the program with the message.
class robot_fault : public error {
public:
  using error::error;
};

// The ground truths a teacher can give (GETTARGET), in the robot interface's units.
enum class target_channel {
  x,             // position across the corridor, cm
  y,             // position along the corridor, cm
  theta,         // heading in [0, 2 pi), counter-clockwise from the world's x axis
  alpha,         // heading modulo pi, in [0, pi): the orientation of the corridor's walls as the
                 // robot sees them (Table 1's alpha), with the walls along the world's y axis
  gesture_left,  // 1 when the person in the current image raises the arm on the image's left
  gesture_right, // 1 when the person in the current image raises the arm on the image's right
  gesture,       // the class of the current image: 0 none, 1 left, 2 right, 3 both
};
// The channels' names (GETTARGET's defaults, the report's and the trace's keys), inline so that
// a robot built without the runtime library (libces_ros.so) spells them the same.
inline constexpr std::pair<std::string_view, target_channel> channel_names[] = {
    {"x", target_channel::x},
    {"y", target_channel::y},
    {"theta", target_channel::theta},
    {"alpha", target_channel::alpha},
    {"gesture_left", target_channel::gesture_left},
    {"gesture_right", target_channel::gesture_right},
    {"gesture", target_channel::gesture},
};
// "x", "y", "theta", "alpha", "gesture_left", "gesture_right", "gesture".
constexpr std::string_view channel_name(target_channel c) {
  for (const auto& [name, ch] : channel_names)
    if (ch == c) return name;
  return "?";
}

struct robot_constants {
  double xhome = 0, yhome = 0; // cm
  double xa = 0, ya = 0;       // cm
  double xb = 0, yb = 0;       // cm
  double max_trans_vel = 0;    // cm/s
  double max_rot_vel = 0;      // rad/s
};

struct odometry_reading {
  double rotation = 0; // rad since the previous reading, counter-clockwise positive
  double transl = 0;   // cm since the previous reading, forward positive
};

// What a robot (simulated or real) provides. All calls may throw ces::time_up.
class robot {
public:
  virtual ~robot() = default;
  virtual void get_sonar(std::span<double, sonar_count> ranges_cm) = 0;
  virtual odometry_reading get_odometry() = 0;
  virtual void get_image(std::span<double, image_pixels> pixels) = 0;
  virtual void set_velocity(double trans_cm_s, double rot_rad_s) = 0;
  virtual void horn() = 0;
  virtual bool get_button() = 0;
  // The teacher's value of a ground-truth channel now (a real robot might ask a person).
  virtual double target(target_channel c) = 0;
  virtual robot_constants constants() const = 0;
  // Seconds since the start of the run (simulated time in the simulator).
  virtual double time() const = 0;

  // Lifecycle and measurement hooks; a real driver may ignore them.
  // GETTARGET(&v) handed the value of channel c to the variable named `name`.
  virtual void note_target(std::string_view name, target_channel c, double value) {
    (void)name, (void)c, (void)value;
  }
  // The program's estimate of channel c (see record_estimate below), with the true value.
  virtual void note_estimate(target_channel c, double estimate, double truth) {
    (void)c, (void)estimate, (void)truth;
  }
  // Extra values to put into the current cycle of the trace (e.g. an estimate's samples).
  virtual void note_trace_values(std::string_view name, std::span<const double> values) {
    (void)name, (void)values;
  }
  // A .train() call whose target matched no GETTARGET (counted in the report).
  virtual void note_unattributed_train() {}
  // The run is over: write the report and the trace. Called once by ces::finish_run().
  virtual void finish() {}

  // Snapshots of a replayable run (ces/replay.hpp, docs/debugging.md): the robot's whole state
  // appended to `out` as bytes, and restored from them (consumed from `in`). `digest`: only
  // what the run's course depends on (not measurements such as the process's memory), for the
  // per-cycle check of a replay. A robot that does not override them cannot be replayed
  // (ces::error). Inline, as every member here, so that a robot built without the runtime
  // library (libces_ros.so) has the interface's vtable.
  virtual void save_state(std::string&, bool) const {
    throw error("this robot cannot record snapshots: its inputs come from outside the program (a "
                "ROS robot: record a bag; docs/debugging.md, \"What cannot be replayed\")");
  }
  virtual void load_state(std::string_view&) {
    throw error("this robot cannot restore snapshots: its inputs come from outside the program (a "
                "ROS robot: record a bag; docs/debugging.md, \"What cannot be replayed\")");
  }
  // A replay stopped: the cycle in progress is not part of the replayed run's trace.
  virtual void stop_replay() {}
};

// The robot the capital names talk to. The first call creates the default simulator from
// ces::default_sim_options() and the seed in force (ces::current_seed()).
robot& current_robot();
// Installs a robot (a real driver, or a simulator built with other options); nullptr drops
// the current one, so that the next current_robot() creates a fresh default simulator.
void set_robot(std::unique_ptr<robot> r);
// True when a robot exists (current_robot() was called or set_robot installed one).
bool has_robot();

// Which robot current_robot() creates when none is installed: the simulator, or the ROS backend
// (ces/ros.hpp, loaded at run time). The program flags --robot and --ros-arg fill it.
enum class robot_kind { sim, ros };
struct robot_choice {
  robot_kind kind = robot_kind::sim;
  std::string node_name;             // the ROS node's name; empty: "ces_program"
  std::vector<std::string> ros_args; // ROS remappings and private parameters ("_timeout:=5")
};
robot_choice& default_robot_choice();

// ---- GETTARGET's binding table: variable name -> ground-truth channel ----
//
// The table starts empty: a program binds the names of the variables it passes to GETTARGET
// (e.g. ces::bind_target("myX", ces::target_channel::x)) before its first GETTARGET. A binding
// made here replaces one of the same name; bindings are process-wide.
void bind_target(std::string name, target_channel c);
void unbind_target(std::string_view name);
// The channel bound to `name`; throws ces::error naming it (and listing the bound names) when
// it is unbound.
target_channel bound_channel(std::string_view name);
// The bound names, sorted, with their channels.
std::vector<std::pair<std::string, target_channel>> target_bindings();
// Turns GETTARGET's stringified argument ("&myX", "& (myX)") into a name.
std::string target_name_from_expression(std::string_view expression);
// GETTARGET(&v) without the macro: the current value of the channel bound to `name`.
double get_target_value(std::string_view name);

template <class T>
void get_target(T* v, const char* expression) {
  if (!v) throw error(std::string("GETTARGET(") + expression + "): null pointer");
  const double value = get_target_value(target_name_from_expression(expression));
  if constexpr (std::is_arithmetic_v<T>)
    *v = static_cast<T>(value);
  else
    *v = value; // e.g. a prob<double>: the point mass at the target
}
template <class T>
requires(!std::is_pointer_v<T>) void get_target(T& v, const char* expression) {
  get_target(&v, expression);
}

// ---- How the program's estimates reach the report ----
//
// record_estimate(name, estimate): the program's current point estimate of a ground truth.
//   `name` is a channel name ("x", "y", "theta", "alpha", "gesture_left", "gesture_right",
//   "gesture") or a bound target name; the truth is the channel's value now. Units
//   are the channel's (cm, rad; for gesture_left/right the probability that the arm is raised,
//   an error when it is on the wrong side of 0.5).
// record_train(estimate, target): what .train() calls (spec §5: "records the error of x
//   against target"). The pair is attributed to the most recent GETTARGET, not yet matched,
//   that handed out exactly `target` (Table 1 calls x.train(xTarget) right after
//   GETTARGET(&xTarget)); one that matches none is counted as unattributed.
// record_train(estimate, target, target_name): the same when the caller knows the target's
//   variable name (cesc can pass it): the name is looked up in the binding table.
// The distribution forms take a distribution's atoms or samples and their probabilities
//   (empty weights: equal) and reduce them to the channel's natural point estimate: the
//   weighted mean for x, y and the gestures (for a 0/1 gesture: the probability of 1), the
//   circular mean for theta (period 2 pi) and alpha (period pi), so that a distribution
//   straddling alpha's wrap-around at 0 / pi is not averaged to pi / 2.
// All do nothing when no robot exists. They never throw for a missing robot; an unknown name
// throws ces::error.
void record_estimate(std::string_view name, double estimate);
void record_train(double estimate, double target);
void record_train(double estimate, double target, std::string_view target_name);
void record_estimate(std::string_view name, std::span<const double> values,
                     std::span<const double> weights);
void record_train(std::span<const double> values, std::span<const double> weights, double target);
// What .train() can call in every case (the learning runtime's hook): `label` is the target's
// variable name when known; a label that is empty or not bound (e.g. a call site) falls back to
// matching `target` against the GETTARGETs, so this form never throws for the label.
void record_train(std::span<const double> values, std::span<const double> weights, double target,
                  std::string_view label);
// The point estimate the distribution forms use.
double point_estimate(target_channel c, std::span<const double> values,
                      std::span<const double> weights);
// Adds values to the current trace cycle under `name` (e.g. samples of a distribution).
void trace_values(std::string_view name, std::span<const double> values);

namespace detail {
template <class A>
std::span<double> writable_doubles(A& a, std::size_t needed, const char* what) {
  using D = std::remove_cvref_t<A>;
  if constexpr (std::is_array_v<D>) {
    static_assert(std::is_same_v<std::remove_extent_t<D>, double>, "an array of double is needed");
    static_assert(std::extent_v<D> >= 1, "array size");
    if (std::extent_v<D> < needed)
      throw error(std::string(what) + ": the array has " + std::to_string(std::extent_v<D>) +
                  " elements, " + std::to_string(needed) + " are needed");
    return std::span<double>(a, std::extent_v<D>);
  } else if constexpr (std::is_pointer_v<D>) {
    static_assert(std::is_same_v<std::remove_cv_t<std::remove_pointer_t<D>>, double>,
                  "a pointer to double is needed");
    if (!a) throw error(std::string(what) + ": null pointer");
    return std::span<double>(a, needed); // a C caller vouches for the size, as in the paper
  } else {
    std::span<double> s(std::data(a), std::size(a));
    if (s.size() < needed)
      throw error(std::string(what) + ": the buffer has " + std::to_string(s.size()) +
                  " elements, " + std::to_string(needed) + " are needed");
    return s;
  }
}
} // namespace detail

} // namespace ces

// ---- The paper's capital names ----

template <class A>
void GETSONAR(A&& ranges) {
  std::span<double> s = ces::detail::writable_doubles(ranges, ces::sonar_count, "GETSONAR");
  ces::current_robot().get_sonar(std::span<double, ces::sonar_count>(s.data(), ces::sonar_count));
}

template <class A>
void GETIMAGE(A&& pixels) {
  std::span<double> s = ces::detail::writable_doubles(pixels, ces::image_pixels, "GETIMAGE");
  ces::current_robot().get_image(std::span<double, ces::image_pixels>(s.data(), ces::image_pixels));
}

template <class O>
void GETODOM(O* o) {
  if (!o) throw ces::error("GETODOM: null pointer");
  const ces::odometry_reading r = ces::current_robot().get_odometry();
  o->rotation = r.rotation;
  o->transl = r.transl;
}
template <class O>
requires(!std::is_pointer_v<O>) void GETODOM(O& o) {
  GETODOM(&o);
}

inline void SETVEL(double trans_cm_s, double rot_rad_s) {
  ces::current_robot().set_velocity(trans_cm_s, rot_rad_s);
}
inline void HORN() {
  ces::current_robot().horn();
}
inline bool GETBUTTON() {
  return ces::current_robot().get_button();
}

#ifndef CES_NO_ROBOT_MACROS
#define GETTARGET(p) ::ces::get_target((p), #p)
#define XHOME (::ces::current_robot().constants().xhome)
#define YHOME (::ces::current_robot().constants().yhome)
#define XA (::ces::current_robot().constants().xa)
#define YA (::ces::current_robot().constants().ya)
#define XB (::ces::current_robot().constants().xb)
#define YB (::ces::current_robot().constants().yb)
#define MAXTRANSVEL (::ces::current_robot().constants().max_trans_vel)
#define MAXROTVEL (::ces::current_robot().constants().max_rot_vel)
#endif
