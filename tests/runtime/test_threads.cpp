// The sample loops shared among threads (parallel.hpp) give bit-identical results for 1 and 2
// threads (and 3, an uneven split), with the same draws and the same errors.
#include <ces/ces.hpp>
#include <ces/parallel.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "support.hpp"

using namespace ces;

namespace {

struct thread_count {
  explicit thread_count(std::size_t n) : old(threads()) { set_threads(n); }
  ~thread_count() { set_threads(old); }
  std::size_t old;
};

// Every operation below on N = 200000 samples (well above detail::min_parallel_items), then the
// results' bits and the engine's next draw.
struct outcome {
  std::vector<double> a, b, c, d;
  std::vector<int> e;
  double next = 0.0;
};

outcome run_with(std::size_t n_threads) {
  thread_count t(n_threads);
  ces_test::sampling s(200000, 17);
  const prob<double> x = NORMAL1D(1.0, 0.5);
  const prob<double> theta = UNIFORM1D(0.0, M_PI);
  outcome o;
  o.a = (x + theta).values();      // combine, split at the offset's wrap
  o.b = (x * cos(theta)).values(); // map, then combine
  o.c = atan2(x, 2.0 * theta).values();
  o.d = (-x / 3.0 + 1.0).values(); // unary, mixed
  o.e = (prob<int>(UNIFORM1D(0.0, 1000.0)) % 7).values();
  o.next = UNIFORM1D(0.0, 1.0).values().front();
  return o;
}

bool same_bits(const std::vector<double>& p, const std::vector<double>& q) {
  return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) == 0;
}

} // namespace

TEST_CASE("type-I operations give bit-identical results with 1, 2 and 3 threads", "[threads]") {
  const outcome one = run_with(1), two = run_with(2), three = run_with(3);
  REQUIRE(one.a.size() == 200000);
  for (const outcome* o : {&two, &three}) {
    CHECK(same_bits(one.a, o->a));
    CHECK(same_bits(one.b, o->b));
    CHECK(same_bits(one.c, o->c));
    CHECK(same_bits(one.d, o->d));
    CHECK(one.e == o->e);
    CHECK(one.next == o->next); // the same draws were taken in the same order
  }
}

TEST_CASE("errors inside a shared sample loop are the sequential loop's errors", "[threads]") {
  for (std::size_t n : {1u, 2u}) {
    thread_count t(n);
    ces_test::sampling s(100000, 5);
    const prob<int> i = prob<int>(UNIFORM1D(0.0, 10.0)); // about 10% zeros
    CHECK_THROWS_WITH(prob<int>(7) / i, Catch::Contains("by a value that can be zero"));
    const prob<double> x = UNIFORM1D(-1.0, 1.0);
    CHECK_THROWS_WITH(sqrt(x), Catch::Contains("NaN"));
  }
}

TEST_CASE("CES_THREADS and set_threads", "[threads]") {
  thread_count t(3);
  CHECK(threads() == 3);
  set_threads(0); // back to the default: CES_THREADS or the hardware's cores
  CHECK(threads() >= 1);
}
