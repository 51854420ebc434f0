// The worked examples of the paper's §2, compared exactly: printed as the paper prints them and
// atom by atom (values exactly, probabilities to within rounding of one product).
#include "support.hpp"

#include <utility>
#include <vector>

using namespace ces;
using ces_test::str;

namespace {
template <class T>
void require_atoms(const prob<T>& x, const std::vector<std::pair<T, double>>& expected) {
  REQUIRE(x.is_exact());
  const auto atoms = support(x);
  REQUIRE(atoms.size() == expected.size());
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    CHECK(atoms[i].first == expected[i].first);
    CHECK(atoms[i].second == Approx(expected[i].second).margin(1e-15));
  }
}
} // namespace

TEST_CASE("§2.1 conversion to the base type is the expectation", "[paper]") {
  prob<double> x = {{1, 0.3}, {2, 0.7}};
  double y = x;
  CHECK(y == Approx(1.7).margin(1e-15));
  CHECK(fmt::format("{}", y) == "1.7");
  // "the expectation of certain base types (e.g., int) might not be part of their domains, in
  // which case the result will be truncated"
  prob<int> b = {{0, 0.3}, {1, 0.7}};
  CHECK(double(b) == Approx(0.7).margin(1e-15));
  CHECK(int(b) == 0);
}

TEST_CASE("§2.1 point masses and enumerations", "[paper]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  CHECK(str(x) == "{{1, 0.5}, {2, 0.5}}");
  x = 3;
  CHECK(str(x) == "{{3, 1}}");
  CHECK(x.size() == 1);
}

TEST_CASE("§2.2 type-I multiplication of independent variables", "[paper]") {
  prob<int> x = {{1, 0.2}, {2, 0.8}};
  prob<int> y = {{1, 0.5}, {2, 0.5}};
  prob<int> z = x * y;
  require_atoms(z, {{1, 0.1}, {2, 0.5}, {4, 0.4}});
  CHECK(str(z) == "{{1, 0.1}, {2, 0.5}, {4, 0.4}}");
}

TEST_CASE("§2.2 type-II multiplication (Bayes rule)", "[paper]") {
  prob<int> x = {{1, 0.2}, {2, 0.8}};
  prob<int> y = {{1, 0.5}, {2, 0.5}};
  prob<int> z = multiply(x, y);
  require_atoms(z, {{1, 0.2}, {2, 0.8}});
  CHECK(str(z) == "{{1, 0.2}, {2, 0.8}}");
}

TEST_CASE("§2.3 the problock", "[paper]") {
  prob<int> x = {{3, 0.4}, {4, 0.6}};
  prob<int> y = {{6, 0.2}, {7, 0.8}};
  prob<int> z;
  // The paper's stated result and its sentence "execute the then-clause with .4 probability"
  // need the condition x < 3.5 (docs/paper-errata.md).
  problock(inputs(x, y), outputs(z), [&](int& x, int& y, int& z) {
    if (x < 3.5)
      z = 0;
    else
      z = y;
  });
  require_atoms(z, {{0, 0.4}, {6, 0.12}, {7, 0.48}});
  CHECK(str(z) == "{{0, 0.4}, {6, 0.12}, {7, 0.48}}");
}

TEST_CASE("§2.3 the problock as printed (x > 3.5) takes the then-clause with probability .6",
          "[paper]") {
  prob<int> x = {{3, 0.4}, {4, 0.6}};
  prob<int> y = {{6, 0.2}, {7, 0.8}};
  prob<int> z;
  problock(inputs(x, y), outputs(z), [&](int& x, int& y, int& z) {
    if (x > 3.5)
      z = 0;
    else
      z = y;
  });
  require_atoms(z, {{0, 0.6}, {6, 0.08}, {7, 0.32}});
}

TEST_CASE("§2.3 dependence: the same statements inside and outside a problock", "[paper]") {
  prob<int> x = {{10, 0.4}, {20, 0.6}};
  prob<int> y;
  problock(inputs(x), outputs(y), [&](int& x, int& y) {
    y = x;
    y = y - x;
  });
  require_atoms(y, {{0, 1.0}});
  CHECK(str(y) == "{{0, 1}}");

  prob<int> y2 = x;
  y2 = y2 - x;
  // Type-I: y2 and x are independent. The paper prints {{-10, 0.16}, {0, 0.48}, {10, 0.36}};
  // its own definition of type-I operations gives the values below (docs/paper-errata.md).
  require_atoms(y2, {{-10, 0.24}, {0, 0.52}, {10, 0.24}});
}

TEST_CASE("§2.4 sampled constants and type-I operations", "[paper]") {
  ces_test::sampling s(1000);
  prob<double> x = UNIFORM1D(0.0, 1.0);
  prob<double> y = NORMAL1D(0.0, 1.0);
  prob<double> z = x + y;
  CHECK_FALSE(z.is_exact());
  CHECK(z.size() == 1000);
  ces_test::check_within(mean(z), 0.5, std::sqrt((1.0 / 12 + 1.0) / 1000));
}
