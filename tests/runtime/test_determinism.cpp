// One seeded engine: the same seed gives bit-identical results; another seed differs.
#include "support.hpp"

#include <string>

using namespace ces;

namespace {
// A little of everything: library draws, type-I, problock, multiply, truncate.
std::string pipeline() {
  prob<double> x = UNIFORM1D(0.0, M_PI);
  prob<double> y = NORMAL1D(1.0, 0.5);
  prob<int> coin = {{0, 0.5}, {1, 0.5}};
  prob<double> t;
  problock(inputs(x, coin), outputs(t),
           [&](double& x, int& coin, double& t) { t = coin ? x : x + M_PI; });
  prob<double> z = multiply(t, y + 1.0);
  z.truncate(0.01);
  std::string out;
  for (double v : z.values()) out += fmt::format("{:a} ", v);
  out += fmt::format("{}", sample(x * y));
  return out;
}
} // namespace

TEST_CASE("the same seed gives bit-identical results, another seed differs", "[determinism]") {
  ces_test::sampling s(2000, 7);
  const std::uint64_t first = ces::current_seed();
  const std::string a = pipeline();
  ces::seed(first);
  const std::string b = pipeline();
  ces::seed(first + 1);
  const std::string c = pipeline();
  CHECK(a == b);
  CHECK(a != c);
  CHECK(ces::current_seed() == first + 1);
}
