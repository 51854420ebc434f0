// Configuration and the single random engine (see config.hpp for the why, random.hpp for the
// engine: a counter-based generator keyed by the seed, one position in its stream of blocks).
#include <ces/config.hpp>
#include <ces/error.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <cstdlib>
#include <limits>
#include <string>

#include "core/engine_snapshot.hpp"
#include "kernels/random.hpp"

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

// The position in the stream: the next block to read, and the words of the block scalar draws
// are reading (word_index == 4: none left).
struct engine_state {
  std::uint64_t seed = default_seed;
  std::uint64_t next_block = 0;
  detail::stream_block words{};
  unsigned word_index = 4;
  // A Box-Muller pair's second value, returned by the next standard_normal().
  double spare_normal = 0.0;
  bool has_spare_normal = false;
  engine_state() {
    if (std::getenv("CES_SEED"))
      seed = parse_env_uint("CES_SEED", 0, std::numeric_limits<std::uint64_t>::max());
  }
  void restart(std::uint64_t s) {
    seed = s;
    next_block = 0;
    word_index = 4;
    has_spare_normal = false;
  }
};

engine_state& state() {
  // The one random engine of the process (spec: one stream, so one seed gives one run).
  static engine_state s;
  return s;
}

} // namespace

// Sample buffers are large (8 MB at N = 10^6) and short-lived. glibc returns such blocks to the
// kernel on free and faults them in again on the next allocation, which would make page faults
// the largest cost of type-I operations (docs/performance.md). So freed memory stays in the
// process: allocations up to 256 MB come from the heap and the heap is trimmed only past 1 GB.
static void keep_freed_memory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
#endif
}

namespace {
bool& training_flag() {
  static bool on = false; // the mode of the whole process, read wherever .train() is compiled
  return on;
}
} // namespace

runtime_config& config() {
  // The process's configuration (CES_SAMPLES, CES_SEED, ... read once at first use).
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
  state().restart(s);
}

std::uint64_t current_seed() {
  return state().seed;
}

namespace detail {

scalar_engine::result_type scalar_engine::operator()() {
  engine_state& s = state();
  if (s.word_index == 4) {
    s.words = block(s.seed, s.next_block++);
    s.word_index = 0;
  }
  return s.words.word[s.word_index++];
}

scalar_engine& engine() {
  // The scalar draws share the engine's seed: one per process, as the engine.
  static scalar_engine e;
  return e;
}

bulk_stream reserve_blocks(std::uint64_t blocks) {
  engine_state& s = state();
  const bulk_stream r{s.seed, s.next_block};
  s.next_block += blocks;
  return r;
}

std::size_t sample_count() {
  const std::size_t n = config().samples;
  if (n == 0 || n > max_samples)
    throw error(fmt::format("ces::config().samples = {} is out of range [1, {}]", n, max_samples));
  return n;
}

double uniform01() {
  return to_unit_interval(engine()());
}

// Lemire's multiply-and-reject: the high word of w * n is uniform in [0, n) once the low words
// that would favour some results (those below 2^64 mod n) are rejected.
std::uint64_t uniform_index(std::uint64_t n) {
  if (n == 0) throw error("ces::detail::uniform_index(n): n must be at least 1");
  unsigned __int128 m = static_cast<unsigned __int128>(engine()()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<unsigned __int128>(engine()()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

double standard_normal() {
  engine_state& s = state();
  if (s.has_spare_normal) {
    s.has_spare_normal = false;
    return s.spare_normal;
  }
  const double u1 = to_open_unit_interval(engine()());
  const double u2 = to_unit_interval(engine()());
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * M_PI * u2;
  s.spare_normal = r * std::sin(angle);
  s.has_spare_normal = true;
  return r * std::cos(angle);
}

void save_engine_state(std::string& out) {
  const engine_state& s = state();
  const runtime_config& c = config();
  auto put = [&](const auto& v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(s.seed), put(s.next_block), put(s.words), put(s.word_index), put(s.spare_normal);
  put(s.has_spare_normal);
  put(c.samples), put(c.exact_limit), put(c.resample_ess), put(c.multiply_min_ess);
  put(c.standardize_inputs), put(c.learning_rate);
}

void load_engine_state(std::string_view& in) {
  engine_state& s = state();
  runtime_config& c = config();
  auto get = [&](auto& v) {
    if (in.size() < sizeof v) throw error("a snapshot's engine state is truncated");
    std::memcpy(&v, in.data(), sizeof v);
    in.remove_prefix(sizeof v);
  };
  get(s.seed), get(s.next_block), get(s.words), get(s.word_index), get(s.spare_normal);
  get(s.has_spare_normal);
  get(c.samples), get(c.exact_limit), get(c.resample_ess), get(c.multiply_min_ess);
  get(c.standardize_inputs), get(c.learning_rate);
}

} // namespace detail
bool training() {
  return training_flag();
}
void set_training(bool on) {
  training_flag() = on;
}

} // namespace ces
