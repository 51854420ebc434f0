// Exact values: construction, merging, conversions, the observation API, printing, and exact
// type-I results (compared exactly).
#include "support.hpp"

#include <sstream>
#include <vector>

using namespace ces;
using ces_test::str;

TEST_CASE("equal values of an enumeration are merged and sorted", "[exact]") {
  prob<int> x = {{2, 0.25}, {1, 0.5}, {2, 0.25}};
  REQUIRE(x.is_exact());
  CHECK(x.size() == 2);
  CHECK(str(x) == "{{1, 0.5}, {2, 0.5}}");
  CHECK(mass(x, 2) == 0.5);
  CHECK(mass(x, 7) == 0.0);
}

TEST_CASE("a constructor's arguments construct one value", "[exact]") {
  prob<std::vector<double>> v(2);
  REQUIRE(v.is_exact());
  REQUIRE(v.size() == 1);
  CHECK(v.values()[0] == std::vector<double>{0.0, 0.0});
  prob<double> p(2.5);
  CHECK(double(p) == 2.5);
  prob<double> d;
  CHECK(str(d) == "{{0, 1}}");
}

TEST_CASE("prob<vector<double>> converts to the elementwise mean", "[exact]") {
  prob<std::vector<double>> v = {{{1.0, 2.0}, 0.5}, {{3.0, 6.0}, 0.5}};
  std::vector<double> m = v;
  CHECK(m == std::vector<double>{2.0, 4.0});
}

TEST_CASE("observation API on exact values", "[exact]") {
  prob<int> x = {{1, 0.2}, {2, 0.3}, {5, 0.5}};
  CHECK(mean(x) == Approx(0.2 + 0.6 + 2.5).margin(1e-15));
  const double m = 3.3;
  const double var = 0.2 * (1 - m) * (1 - m) + 0.3 * (2 - m) * (2 - m) + 0.5 * (5 - m) * (5 - m);
  CHECK(variance(x) == Approx(var).margin(1e-14));
  CHECK(stddev(x) == Approx(std::sqrt(var)).margin(1e-14));
  CHECK(quantile(x, 0.0) == 1);
  CHECK(quantile(x, 0.2) == 1);
  CHECK(quantile(x, 0.21) == 2);
  CHECK(quantile(x, 0.5) == 2);
  CHECK(quantile(x, 0.51) == 5);
  CHECK(quantile(x, 1.0) == 5);
  const auto s = support(x);
  REQUIRE(s.size() == 3);
  CHECK(s[2].first == 5);
  CHECK(s[2].second == 0.5);
  CHECK(x.is_exact());
  CHECK(x.size() == 3);
  const int draw = sample(x);
  CHECK((draw == 1 || draw == 2 || draw == 5));
}

TEST_CASE("comparisons give prob<bool>, and P() reads it", "[exact]") {
  prob<int> x = {{1, 0.25}, {2, 0.25}, {3, 0.5}};
  prob<bool> b = x > 1;
  CHECK(P(b) == 0.75);
  CHECK(P(x == 3) == 0.5);
  CHECK(P(x != 3) == 0.5);
  CHECK(P(2 <= x) == 0.75);
  CHECK(P(!(x > 1)) == 0.25);
  CHECK(P((x > 1) && (x < 3)) == Approx(0.75 * 0.5).margin(1e-15)); // independent operands
  CHECK(double(b) == 0.75);                                         // explicit conversion
  STATIC_REQUIRE_FALSE(std::is_convertible_v<prob<bool>, bool>);
  STATIC_REQUIRE_FALSE(std::is_constructible_v<bool, prob<bool>>);
  STATIC_REQUIRE(std::is_convertible_v<prob<double>, double>);
}

TEST_CASE("mixed operations with plain values", "[exact]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  CHECK(str(x + 1) == "{{2, 0.5}, {3, 0.5}}");
  CHECK(str(10 - x) == "{{8, 0.5}, {9, 0.5}}");
  CHECK(str(x * 2.5) == "{{2.5, 0.5}, {5, 0.5}}");
  CHECK(str(-x) == "{{-2, 0.5}, {-1, 0.5}}");
  prob<double> h = x / 2.0;
  CHECK(str(h) == "{{0.5, 0.5}, {1, 0.5}}");
  CHECK(str(x % 2) == "{{0, 0.5}, {1, 0.5}}");
}

TEST_CASE("the same variable twice in a type-I operation is two independent draws", "[exact]") {
  prob<int> x = {{0, 0.5}, {1, 0.5}};
  CHECK(str(x - x) == "{{-1, 0.25}, {0, 0.5}, {1, 0.25}}");
  CHECK(str(x + x) == "{{0, 0.25}, {1, 0.5}, {2, 0.25}}");
}

TEST_CASE("compound assignments and increments", "[exact]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  x += 1;
  CHECK(str(x) == "{{2, 0.5}, {3, 0.5}}");
  x *= prob<int>{{1, 0.5}, {-1, 0.5}};
  CHECK(str(x) == "{{-3, 0.25}, {-2, 0.25}, {2, 0.25}, {3, 0.25}}");
  prob<double> d = 1.0;
  d /= 4;
  CHECK(str(d) == "{{0.25, 1}}");
  prob<int> i = 1;
  ++i;
  i++;
  CHECK(str(i) == "{{3, 1}}");
  prob<int> k = 7;
  k += 0.9; // prob<int> stays prob<int>: the result converts back (truncation)
  CHECK(str(k) == "{{7, 1}}");
}

TEST_CASE("lifted cmath functions on exact values", "[exact]") {
  prob<double> a = {{0.0, 0.5}, {M_PI, 0.5}};
  CHECK(str(cos(a)) == "{{-1, 0.5}, {1, 0.5}}");
  prob<double> b = {{-2.0, 0.5}, {2.0, 0.5}};
  CHECK(str(fabs(b)) == "{{2, 1}}");
  CHECK(str(pow(b, 2.0)) == "{{4, 1}}");
  CHECK(str(max(b, 0.0)) == "{{0, 0.5}, {2, 0.5}}");
  CHECK(str(min(b, prob<double>(1.0))) == "{{-2, 0.5}, {1, 0.5}}");
  CHECK(str(atan2(prob<double>(1.0), prob<double>(1.0))) ==
        fmt::format("{{{{{}, 1}}}}", std::atan2(1.0, 1.0)));
  CHECK(str(sqrt(prob<double>{{4.0, 0.5}, {9.0, 0.5}})) == "{{2, 0.5}, {3, 0.5}}");
}

TEST_CASE("prob<int> converts to prob<double> atom by atom", "[exact]") {
  prob<int> i = {{1, 0.5}, {2, 0.5}};
  prob<double> d = i;
  CHECK(str(d) == "{{1, 0.5}, {2, 0.5}}");
}

TEST_CASE("exact results stay exact up to the exact limit, then are sampled", "[exact]") {
  ces_test::sampling s(100);
  prob<int> a = UNIFORMINT(1, 10);
  prob<int> b = UNIFORMINT(1, 10);
  prob<int> c = a + b; // 100 combinations: fits the limit
  REQUIRE(c.is_exact());
  CHECK(mass(c, 2) == Approx(0.01).margin(1e-15));
  CHECK(mass(c, 11) == Approx(0.1).margin(1e-15));
  prob<int> d = a + prob<int>(UNIFORMINT(1, 11)); // 110 combinations: sampled
  CHECK_FALSE(d.is_exact());
  CHECK(d.size() == 100);
  ces::config().exact_limit = 1000;
  CHECK((a + prob<int>(UNIFORMINT(1, 11))).is_exact());
  ces::config().exact_limit = 0;
}

TEST_CASE("printing with fmt and iostreams", "[exact]") {
  prob<int> z = {{0, 0.4}, {6, 0.12}, {7, 0.48}};
  std::ostringstream os;
  os << z;
  CHECK(os.str() == "{{0, 0.4}, {6, 0.12}, {7, 0.48}}");
  prob<bool> b = prob<int>{{0, 0.5}, {1, 0.5}} > 0;
  CHECK(str(b) == "{{false, 0.5}, {true, 0.5}}");
  ces_test::sampling s(1000);
  const std::string summary = str(NORMAL1D(0.0, 1.0));
  CHECK(summary.find("mean: ") != std::string::npos);
  CHECK(summary.find("sd: ") != std::string::npos);
  CHECK(summary.find("samples: 1000") != std::string::npos);
}

TEST_CASE("exact library distributions", "[exact]") {
  CHECK(str(BERNOULLI(0.25)) == "{{0, 0.75}, {1, 0.25}}");
  CHECK(str(BERNOULLI(1.0)) == "{{1, 1}}");
  CHECK(str(CATEGORICAL({1.0, 3.0})) == "{{0, 0.25}, {1, 0.75}}");
  CHECK(str(UNIFORMINT(3, 5)) == "{{3, 0.333333333333}, {4, 0.333333333333}, {5, 0.333333333333}}");
  const prob<int> b = BINOMIAL(3, 0.5);
  REQUIRE(b.is_exact());
  CHECK(mass(b, 0) == Approx(0.125).margin(1e-15));
  CHECK(mass(b, 1) == Approx(0.375).margin(1e-15));
  CHECK(str(NORMAL1D(2.0, 0.0)) == "{{2, 1}}");
  CHECK(str(POISSON(0.0)) == "{{0, 1}}");
}

TEST_CASE("truncate on exact values drops atoms below eps, never all", "[exact]") {
  prob<int> x = {{1, 0.005}, {2, 0.5}, {3, 0.495}};
  x.truncate(0.01);
  REQUIRE(x.size() == 2);
  CHECK(mass(x, 2) == Approx(0.5 / 0.995).margin(1e-15));
  prob<int> flat = {{1, 0.25}, {2, 0.25}, {3, 0.25}, {4, 0.25}};
  CHECK(probtrunc(flat, 0.5).size() == 1); // the most probable atom stays
  CHECK(flat.size() == 4);                 // probtrunc returns a copy
}

TEST_CASE("exact multiply on structs with ==", "[exact]") {
  struct cell {
    int x, y;
    bool operator==(const cell&) const = default;
  };
  prob<cell> a = {{cell{0, 0}, 0.5}, {cell{1, 0}, 0.5}};
  prob<cell> b = {{cell{1, 0}, 0.2}, {cell{2, 0}, 0.8}};
  prob<cell> c = multiply(a, b);
  REQUIRE(c.size() == 1);
  CHECK(c.values()[0] == cell{1, 0});
}
