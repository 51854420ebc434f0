// Private: the simulator's random streams. Uniform and normal draws are computed here from the
// engine's raw 64-bit output, so a run is bit-identical whatever the standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace ces::sim_detail {

// Streams of one simulator (each its own engine).
enum stream : std::uint32_t {
  stream_start = 1,
  stream_sonar,
  stream_odometry,
  stream_people,
  stream_dispatcher,
  stream_camera
};

inline std::mt19937_64 make_engine(std::uint64_t seed, std::uint32_t stream,
                                   std::uint64_t sub = 0) {
  std::seed_seq seq{
      static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), stream,
      static_cast<std::uint32_t>(sub),  static_cast<std::uint32_t>(sub >> 32),  0xCE5u};
  return std::mt19937_64(seq);
}

inline double uniform(std::mt19937_64& e) {
  return static_cast<double>(e() >> 11) * 0x1.0p-53;
}
inline double uniform(std::mt19937_64& e, double a, double b) {
  return a + (b - a) * uniform(e);
}
// Box-Muller: one normal from two uniforms (no cached state, so streams stay simple).
inline double normal(std::mt19937_64& e) {
  double u1 = uniform(e);
  const double u2 = uniform(e);
  if (u1 < 1e-300) u1 = 1e-300;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}
inline double sign(std::mt19937_64& e) {
  return (e() >> 63) ? 1.0 : -1.0;
}
inline std::uint64_t index(std::mt19937_64& e, std::uint64_t n) {
  return static_cast<std::uint64_t>(uniform(e) * static_cast<double>(n)) % n;
}

} // namespace ces::sim_detail
