// Configuration and the single random engine (see config.hpp for the why).
#include <ces/config.hpp>
#include <ces/error.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "random.hpp"

namespace ces {
namespace {

std::uint64_t parse_env_uint(const char* name, std::uint64_t min, std::uint64_t max) {
  const char* text = std::getenv(name);
  if (!text) return 0;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (*text == '\0' || *end != '\0' || errno == ERANGE || text[0] == '-' || v < min || v > max)
    throw error(fmt::format("{}='{}' is not a whole number in [{}, {}]", name, text, min, max));
  return v;
}

double parse_env_positive(const char* name) {
  const char* text = std::getenv(name);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (*text == '\0' || *end != '\0' || errno == ERANGE || !(v > 0.0) || !std::isfinite(v))
    throw error(fmt::format("{}='{}' is not a finite number > 0", name, text));
  return v;
}

constexpr std::uint64_t default_seed = 1;
constexpr std::uint64_t max_samples = std::numeric_limits<std::uint32_t>::max();

struct engine_state {
  std::uint64_t seed = default_seed;
  std::mt19937_64 engine{default_seed};
  engine_state() {
    if (std::getenv("CES_SEED")) {
      seed = parse_env_uint("CES_SEED", 0, std::numeric_limits<std::uint64_t>::max());
      engine.seed(seed);
    }
  }
};

engine_state& state() {
  static engine_state s;
  return s;
}

} // namespace

// Sample buffers are large (8 MB at N = 10^6) and short-lived. glibc returns such blocks to the
// kernel on free and faults them in again on the next allocation, which made page faults the
// largest cost of type-I operations (docs/performance.md). Keep freed memory in the process
// instead: allocations up to 256 MB come from the heap and the heap is trimmed only past 1 GB.
static void keep_freed_memory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
#endif
}

runtime_config& config() {
  static runtime_config c = [] {
    keep_freed_memory();
    runtime_config r;
    if (std::getenv("CES_SAMPLES")) r.samples = parse_env_uint("CES_SAMPLES", 1, max_samples);
    if (std::getenv("CES_LEARNING_RATE")) r.learning_rate = parse_env_positive("CES_LEARNING_RATE");
    return r;
  }();
  return c;
}

void seed(std::uint64_t s) {
  state().seed = s;
  state().engine.seed(s);
}

std::uint64_t current_seed() {
  return state().seed;
}

namespace detail {

std::mt19937_64& engine() {
  return state().engine;
}

std::size_t sample_count() {
  const std::size_t n = config().samples;
  if (n == 0 || n > max_samples)
    throw error(fmt::format("ces::config().samples = {} is out of range [1, {}]", n, max_samples));
  return n;
}

double uniform01() {
  return std::uniform_real_distribution<double>(0.0, 1.0)(engine());
}

std::uint64_t uniform_index(std::uint64_t n) {
  return std::uniform_int_distribution<std::uint64_t>(0, n - 1)(engine());
}

double standard_normal() {
  return std::normal_distribution<double>(0.0, 1.0)(engine());
}

} // namespace detail
} // namespace ces
