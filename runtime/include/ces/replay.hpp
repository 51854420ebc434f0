// Replaying a run (docs/debugging.md, "Replaying a run").
//
// Design overview
// ---------------
// cesc finds a CES program's main loop (the first top-level `for (;;)` / `while (true)` of its
// main, else its first top-level loop) and puts one statement at the top of the loop's body:
//
//   if (::ces::detail::replay_on &&
//       ::ces::detail::replay_step({::ces::detail::snapshot_of("alpha", "prob<double>", alpha),
//                                   ...})) { ::ces::replay_stop(); ::ces::detail::end_replay(); }
//
// listing every variable in scope there: main's locals declared before the loop, the loop's own
// init variables and the file's non-const globals. A run without the replay flags pays one
// branch per cycle. A recording run (--snapshots DIR) writes, every --snapshot-every N cycles,
// the whole state the rest of the run depends on: the runtime's random engine and configuration,
// the robot's state and these variables; and per cycle a digest of the engine's and the robot's
// state. A replay (--replay DIR --stop-at CYCLE|TIMEs) runs the program's initialisation again
// (deterministic: the same seed and flags), restores the latest snapshot at or before the stop at
// the first loop top, checks every later cycle's digest against the recorded one (refusing with
// ces::error where they differ) and calls replay_stop() at the stop, then ends the run cleanly.
// A cycle is one pass through the top of the main loop, counted from 0.
//
// What a variable's snapshot holds (snapshot_of): a prob<T> its values, weights and state
// (T trivially copyable, e.g. a number or a pose, or a std::vector of numbers); std::vector of
// arithmetic and std::string their elements; a trivially copyable value its bytes (cesc sends a
// type with pointers to snapshot_unsupported instead: an address is not state); an fa<> nothing,
// because outside training its parameters are the weight file's (training runs cannot be recorded).
// An object that keeps its own state (the members save_state(out, digest) and load_state(in), as
// robots have: ces::laser_robot, ces::progress_line) is saved by them, held directly or through a
// std::unique_ptr (the pointer is the initialisation's, the pointee's state the snapshot's); its
// digest part (save_state(out, true)) joins the per-cycle digest, its time() is the run's clock
// when no ces::robot exists (ces-mcl's log), and its stop_replay() is called at the stop.
// Anything else is unsupported: a run asked to record or replay it fails before the program starts
// its loop, naming the variable.
#pragma once

#include <ces/error.hpp>
#include <ces/gaussian_nd.hpp>
#include <ces/prob.hpp>

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace ces {

template <class In, class Out>
class fa;

// Called once, never inlined, when a replay reaches its --stop-at cycle: in gdb,
// `break ces::replay_stop`, then `up` is the top of the main loop in the .ces file.
void replay_stop();

namespace detail {

// prob<T>'s representation, for snapshots only (a friend of prob<T>).
template <class T>
struct prob_access {
  static std::vector<T>& values(prob<T>& p) { return p.values_; }
  static std::vector<double>& weights(prob<T>& p) { return p.weights_; }
  static bool& exact(prob<T>& p) { return p.exact_; }
  static bool plain(const prob<T>& p) { return !p.density() && !p.scores_; }
  static const detail::gaussian_node_t<T>* gauss(const prob<T>& p) {
    if constexpr (detail::has_gaussian_form_v<T>)
      return p.gauss_ ? &p.gauss_ : nullptr;
    else
      return nullptr;
  }
};

inline void put_raw(std::string& out, const void* p, std::size_t n) {
  out.append(static_cast<const char*>(p), n);
}
// Throws ces::error when `in` holds fewer than n bytes (replay.cpp).
void get_raw(std::string_view& in, void* p, std::size_t n);

template <class T>
inline constexpr bool is_arithmetic_vector_v = false;
template <class T>
inline constexpr bool is_arithmetic_vector_v<std::vector<T>> = std::is_arithmetic_v<T>;

// A value of T in a snapshot: trivially copyable (raw bytes: numbers, poses, plain structs) or a
// std::vector of numbers.
template <class T>
inline constexpr bool snapshot_value_v =
    std::is_trivially_copyable_v<T> || is_arithmetic_vector_v<T>;

template <class T>
void put_value(std::string& out, const T& v) {
  if constexpr (std::is_trivially_copyable_v<T>) {
    put_raw(out, &v, sizeof v);
  } else {
    const std::uint64_t n = v.size();
    put_raw(out, &n, sizeof n);
    put_raw(out, v.data(), n * sizeof(typename T::value_type));
  }
}
template <class T>
void get_value(std::string_view& in, T& v) {
  if constexpr (std::is_trivially_copyable_v<T>) {
    get_raw(in, &v, sizeof v);
  } else {
    std::uint64_t n = 0;
    get_raw(in, &n, sizeof n);
    if (n > in.size() / sizeof(typename T::value_type)) get_raw(in, nullptr, in.size() + 1);
    v.resize(n);
    get_raw(in, v.data(), n * sizeof(typename T::value_type));
  }
}

// One variable of the main loop, as cesc registers it.
struct snapshot_var {
  const char* name;
  const char* type; // as cesc spells it; a snapshot's variables must match by name and type
  void* address;
  // Appends the variable's state; false when it cannot be saved at this cycle (a prob<> that
  // still carries a library distribution's density: the snapshot waits for a later cycle).
  bool (*save)(const void* var, std::string& out);
  // Restores what `save` wrote, consuming it from `in`.
  void (*load)(void* var, std::string_view& in);
  bool supported; // false: a run cannot record or replay this variable
  // An object with its own state hooks (below), else null: its part of the per-cycle digest,
  // its clock (seconds; negative: none) and its reaction to the replay's stop.
  void (*digest)(const void* var, std::string& out) = nullptr;
  double (*clock)(const void* var) = nullptr;
  void (*stop)(void* var) = nullptr;
};

// An object that saves and restores its own state (ces::robot's and ces::laser_robot's members).
template <class T>
concept keeps_own_state = std::is_class_v<T> &&
    requires(const T& c, T& m, std::string& out, std::string_view& in) {
  c.save_state(out, true);
  m.load_state(in);
};
template <class T>
concept has_clock = requires(const T& c) {
  { c.time() } -> std::convertible_to<double>;
};
template <class T>
concept has_stop = requires(T& m) {
  m.stop_replay();
};

template <class T>
struct snapshot_io {
  static constexpr bool supported =
      std::is_trivially_copyable_v<T> || snapshot_value_v<T> || std::is_same_v<T, std::string>;
  static bool save(const void* p, std::string& out) {
    const T& v = *static_cast<const T*>(p);
    if constexpr (std::is_same_v<T, std::string>) {
      put_value(out, std::vector<char>(v.begin(), v.end()));
    } else if constexpr (is_arithmetic_vector_v<T>) {
      put_value(out, v);
    } else if constexpr (std::is_trivially_copyable_v<T>) {
      put_raw(out, &v, sizeof v);
    }
    return true;
  }
  static void load(void* p, std::string_view& in) {
    T& v = *static_cast<T*>(p);
    if constexpr (std::is_same_v<T, std::string>) {
      std::vector<char> c;
      get_value(in, c);
      v.assign(c.begin(), c.end());
    } else if constexpr (is_arithmetic_vector_v<T>) {
      get_value(in, v);
    } else if constexpr (std::is_trivially_copyable_v<T>) {
      get_raw(in, &v, sizeof v);
    }
  }
};

template <class T>
struct snapshot_io<prob<T>> {
  static constexpr bool supported = snapshot_value_v<T> && std::default_initializable<T>;
  static bool save(const void* p, std::string& out) {
    auto& x = *const_cast<prob<T>*>(static_cast<const prob<T>*>(p));
    if constexpr (supported) {
      if constexpr (std::is_same_v<T, std::vector<double>>)
        if (const detail::gaussian_nd_ptr* g = prob_access<T>::gauss(x); g && !x.scores()) {
          // The Gaussian form: its parameters, whether it is its own density (which the restored
          // node computes again from the covariance, bit for bit), and its samples (computed
          // now, the numbers the run computes whenever it reads them).
          const char form = 2;
          put_raw(out, &form, 1);
          put_value(out, gaussian_nd_mean(**g));
          put_value(out, gaussian_nd_covariance(**g));
          const char dens = x.density() ? 1 : 0;
          put_raw(out, &dens, 1);
          const std::vector<std::vector<double>>& values = gaussian_nd_values(**g);
          const std::uint64_t n = values.size();
          put_raw(out, &n, sizeof n);
          for (const auto& v : values) put_value(out, v);
          return true;
        }
      if (!prob_access<T>::plain(x)) return false;
      if constexpr (std::is_same_v<T, double>)
        if (const detail::gaussian_ptr* g = prob_access<T>::gauss(x)) {
          // The Gaussian form: its parameters and its samples (computed now, the same numbers
          // the run computes whenever it reads them).
          const char form = 2;
          put_raw(out, &form, 1);
          const double m = gaussian_mean(**g), v = gaussian_variance(**g);
          put_raw(out, &m, sizeof m);
          put_raw(out, &v, sizeof v);
          put_value(out, gaussian_values(**g));
          return true;
        }
      const char exact = prob_access<T>::exact(x) ? 1 : 0;
      put_raw(out, &exact, 1);
      const std::vector<T>& values = prob_access<T>::values(x);
      const std::uint64_t n = values.size();
      put_raw(out, &n, sizeof n);
      for (const T& v : values) put_value(out, v);
      put_value(out, prob_access<T>::weights(x));
    }
    return true;
  }
  static void load(void* p, std::string_view& in) {
    if constexpr (supported) {
      prob<T> x; // a point mass: no density, no scores
      char exact = 0;
      get_raw(in, &exact, 1);
      if constexpr (std::is_same_v<T, double>)
        if (exact == 2) { // the Gaussian form
          double m = 0, v = 0;
          get_raw(in, &m, sizeof m);
          get_raw(in, &v, sizeof v);
          std::vector<double> samples;
          get_value(in, samples);
          if (samples.empty()) get_raw(in, nullptr, in.size() + 1);
          *static_cast<prob<T>*>(p) = gaussian_restored(m, v, std::move(samples));
          return;
        }
      if constexpr (std::is_same_v<T, std::vector<double>>)
        if (exact == 2) { // the Gaussian form
          std::vector<double> m, c;
          get_value(in, m);
          get_value(in, c);
          char dens = 0;
          get_raw(in, &dens, 1);
          std::uint64_t n = 0;
          get_raw(in, &n, sizeof n);
          if (n == 0 || n > in.size()) get_raw(in, nullptr, in.size() + 1);
          std::vector<std::vector<double>> samples(n);
          for (auto& v : samples) get_value(in, v);
          *static_cast<prob<T>*>(p) = gaussian_nd_restored(m, c, std::move(samples), dens != 0);
          return;
        }
      prob_access<T>::exact(x) = exact != 0;
      std::uint64_t n = 0;
      get_raw(in, &n, sizeof n);
      if (n == 0 || n > in.size()) get_raw(in, nullptr, in.size() + 1);
      std::vector<T>& values = prob_access<T>::values(x);
      values.resize(n);
      for (T& v : values) get_value(in, v);
      get_value(in, prob_access<T>::weights(x));
      *static_cast<prob<T>*>(p) = std::move(x);
    }
  }
};

// An object with its own state hooks, held directly (T) or owned through a std::unique_ptr (the
// initialisation makes the object again; the snapshot restores what it holds). A null pointer is
// saved as such and must be null again at the restore.
template <class P, class T>
struct own_state_io {
  static const T* get(const void* p) {
    if constexpr (std::is_same_v<P, T>)
      return static_cast<const T*>(p);
    else
      return static_cast<const P*>(p)->get();
  }
  static T* get(void* p) { return const_cast<T*>(get(static_cast<const void*>(p))); }
  static bool save(const void* p, std::string& out) {
    const T* o = get(p);
    const char present = o ? 1 : 0;
    put_raw(out, &present, 1);
    if (o) o->save_state(out, false);
    return true;
  }
  static void load(void* p, std::string_view& in) {
    char present = 0;
    get_raw(in, &present, 1);
    T* o = get(p);
    if (bool(present) != bool(o))
      throw error(present ? "a snapshot holds an object that this run's pointer does not have"
                          : "a snapshot holds a null pointer where this run has an object");
    if (o) o->load_state(in);
  }
  static void digest(const void* p, std::string& out) {
    if (const T* o = get(p)) o->save_state(out, true);
  }
  static double clock(const void* p) {
    if constexpr (has_clock<T>) {
      const T* o = get(p);
      return o ? double(o->time()) : -1.0;
    }
    return -1.0;
  }
  static void stop(void* p) {
    if constexpr (has_stop<T>)
      if (T* o = get(p)) o->stop_replay();
  }
};

template <class T>
requires keeps_own_state<T>
struct snapshot_io<T> : own_state_io<T, T> {
  static constexpr bool supported = true;
};
template <class T, class D>
requires keeps_own_state<T>
struct snapshot_io<std::unique_ptr<T, D>> : own_state_io<std::unique_ptr<T, D>, T> {
  static constexpr bool supported = true;
};

template <class T>
inline constexpr bool own_state_v = false;
template <class T>
requires keeps_own_state<T>
inline constexpr bool own_state_v<T> = true;
template <class T, class D>
inline constexpr bool own_state_v<std::unique_ptr<T, D>> = keeps_own_state<T>;

// Outside training an approximator's parameters are the weight file's (or its seeded start):
// the replay has them already.
template <class In, class Out>
struct snapshot_io<fa<In, Out>> {
  static constexpr bool supported = true;
  static bool save(const void*, std::string&) { return true; }
  static void load(void*, std::string_view&) {}
};

template <class T>
snapshot_var snapshot_of(const char* name, const char* type, T& v) {
  using U = std::remove_cv_t<T>;
  using io = snapshot_io<U>;
  if constexpr (own_state_v<U>)
    return {name,          type,        const_cast<U*>(&v), &io::save, &io::load,
            io::supported, &io::digest, &io::clock,         &io::stop};
  else
    return {name, type, const_cast<U*>(&v), &io::save, &io::load, io::supported};
}
// A variable cesc knows cannot be saved (a trivially copyable type that holds a pointer).
template <class T>
snapshot_var snapshot_unsupported(const char* name, const char* type, T& v) {
  return {name, type, const_cast<void*>(static_cast<const void*>(&v)), nullptr, nullptr, false};
}

// True while the run records snapshots or replays (set before the program runs).
extern bool replay_on;
// One loop top (replay.cpp): records, restores or checks; true at the replay's stop.
bool replay_step(const snapshot_var* vars, std::size_t count);
inline bool replay_step(std::initializer_list<snapshot_var> vars) {
  return replay_step(vars.begin(), vars.size());
}
// Ends the run after the stop (the robot writes its trace and report up to the stop).
[[noreturn]] void end_replay();

} // namespace detail

// The top of a hand-written C++ program's main loop. cesc inserts the same in the .ces file's
// own frame, so that the caller of replay_stop() is the .ces line (a debugger shows an inlined
// function as a frame of its own):
//   if (::ces::detail::replay_on && ::ces::detail::replay_step({...})) {
//     ::ces::replay_stop();
//     ::ces::detail::end_replay();
//   }
[[gnu::always_inline]] inline void replay_point(std::initializer_list<detail::snapshot_var> vars) {
  if (detail::replay_on) [[unlikely]] {
    if (detail::replay_step(vars.begin(), vars.size())) {
      replay_stop();
      detail::end_replay();
    }
  }
}

} // namespace ces
