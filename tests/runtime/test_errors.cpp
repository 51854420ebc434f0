// Every error case of spec §1-§3 raises ces::error with a message that says what was wrong.
#include "support.hpp"

#include <limits>

using namespace ces;
using Catch::Matchers::Contains;

namespace {
const double nan_value = std::numeric_limits<double>::quiet_NaN();
const double inf_value = std::numeric_limits<double>::infinity();
} // namespace

TEST_CASE("malformed enumerations", "[errors]") {
  CHECK_THROWS_WITH((prob<int>{{1, 0.5}, {2, 0.6}}), Contains("sum to 1.1") && Contains("not 1"));
  CHECK_THROWS_WITH((prob<int>{{1, 0.5}, {2, 0.4}}), Contains("sum to 0.9"));
  CHECK_THROWS_WITH((prob<int>{{1, -0.5}, {2, 1.5}}), Contains("probability -0.5 of entry 0"));
  CHECK_THROWS_WITH((prob<int>{{1, nan_value}, {2, 1.0}}),
                    Contains("entry 0") && Contains("finite"));
  CHECK_THROWS_WITH((prob<int>{{1, inf_value}}), Contains("finite"));
  CHECK_THROWS_WITH((prob<double>{{nan_value, 1.0}}),
                    Contains("enumeration value") && Contains("NaN"));
  CHECK_THROWS_WITH(prob<int>(std::vector<prob<int>::atom>{}), Contains("at least one"));
  CHECK_THROWS_AS(prob<double>(nan_value), ces::error);
  CHECK_NOTHROW(prob<int>{{1, 0.5}, {2, 0.5 + 1e-10}}); // within 1e-9
}

TEST_CASE("bad library parameters", "[errors]") {
  CHECK_THROWS_WITH(UNIFORM1D(1.0, 1.0),
                    Contains("UNIFORM1D") && Contains("b = 1 must be greater than a = 1"));
  CHECK_THROWS_WITH(UNIFORM1D(0.0, nan_value), Contains("UNIFORM1D") && Contains("finite"));
  CHECK_THROWS_WITH(NORMAL1D(0.0, -1.0),
                    Contains("NORMAL1D") && Contains("variance = -1 is negative"));
  CHECK_THROWS_WITH(NORMAL1D(inf_value, 1.0), Contains("NORMAL1D") && Contains("mean"));
  CHECK_THROWS_WITH(BERNOULLI(1.5), Contains("BERNOULLI") && Contains("p = 1.5 is outside [0, 1]"));
  CHECK_THROWS_WITH(BERNOULLI(-0.1), Contains("BERNOULLI"));
  CHECK_THROWS_WITH(UNIFORMINT(3, 2),
                    Contains("UNIFORMINT") && Contains("b = 2 is less than a = 3"));
  CHECK_THROWS_WITH(EXPONENTIAL(0.0), Contains("EXPONENTIAL") && Contains("rate = 0"));
  CHECK_THROWS_WITH(GAMMA(-1.0, 1.0), Contains("GAMMA") && Contains("shape = -1"));
  CHECK_THROWS_WITH(GAMMA(1.0, 0.0), Contains("GAMMA") && Contains("scale = 0"));
  CHECK_THROWS_WITH(BETA(0.0, 1.0), Contains("BETA") && Contains("a = 0"));
  CHECK_THROWS_WITH(BETA(1.0, -2.0), Contains("BETA") && Contains("b = -2"));
  CHECK_THROWS_WITH(POISSON(-1.0), Contains("POISSON") && Contains("mean = -1"));
  CHECK_THROWS_WITH(BINOMIAL(-1, 0.5), Contains("BINOMIAL") && Contains("n = -1 is negative"));
  CHECK_THROWS_WITH(BINOMIAL(3, 2.0), Contains("BINOMIAL") && Contains("p = 2"));
  CHECK_THROWS_WITH(CATEGORICAL({}), Contains("CATEGORICAL") && Contains("at least one"));
  CHECK_THROWS_WITH(CATEGORICAL({1.0, -1.0}), Contains("CATEGORICAL") && Contains("category 1"));
  CHECK_THROWS_WITH(CATEGORICAL({0.0, 0.0}), Contains("CATEGORICAL") && Contains("sum to 0"));
  CHECK_THROWS_WITH(NORMALND({}, {}), Contains("NORMALND") && Contains("empty"));
  CHECK_THROWS_WITH(NORMALND({0.0, 0.0}, {{1.0, 0.0}}), Contains("NORMALND") && Contains("1 rows"));
  CHECK_THROWS_WITH(NORMALND({0.0, 0.0}, {{1.0, 0.5}, {0.0, 1.0}}), Contains("not symmetric"));
  CHECK_THROWS_WITH(NORMALND({0.0, 0.0}, {{1.0, 2.0}, {2.0, 1.0}}),
                    Contains("not positive semi-definite"));
  CHECK_NOTHROW(NORMALND({0.0, 0.0}, {{1.0, 1.0}, {1.0, 1.0}})); // singular but valid
}

TEST_CASE("impossible Bayes updates", "[errors]") {
  prob<int> a = {{1, 0.5}, {2, 0.5}};
  prob<int> b = {{3, 0.5}, {4, 0.5}};
  CHECK_THROWS_WITH(multiply(a, b), Contains("multiply") && Contains("no common support"));
  ces_test::sampling s(1000);
  CHECK_THROWS_WITH(multiply(UNIFORM1D(0.0, 1.0), UNIFORM1D(2.0, 3.0)),
                    Contains("no common support"));
  CHECK_THROWS_WITH(multiply(prob<double>(5.0), UNIFORM1D(0.0, 1.0)),
                    Contains("no common support"));
}

TEST_CASE("bad arguments to truncate, quantile and integer division", "[errors]") {
  prob<int> a = {{1, 0.5}, {0, 0.5}};
  CHECK_THROWS_WITH(a.truncate(1.0), Contains("truncate") && Contains("eps = 1 is outside [0, 1)"));
  CHECK_THROWS_WITH(probtrunc(a, -0.1), Contains("eps = -0.1"));
  CHECK_THROWS_WITH(quantile(a, 1.5), Contains("quantile") && Contains("q = 1.5"));
  CHECK_THROWS_WITH(10 / a, Contains("integer '/'") && Contains("zero"));
  CHECK_THROWS_WITH(a % a, Contains("integer '%'"));
  CHECK_NOTHROW(10.0 / prob<double>(a)); // floating point division follows IEEE
}

TEST_CASE("operations that produce NaN are refused", "[errors]") {
  prob<double> a = {{-1.0, 0.5}, {4.0, 0.5}};
  CHECK_THROWS_WITH(sqrt(a), Contains("produced NaN"));
  CHECK_THROWS_WITH(a * (0.0 / 0.0 + a), Contains("NaN"));
  ces_test::sampling s(1000);
  CHECK_THROWS_WITH(log(NORMAL1D(0.0, 1.0)), Contains("produced NaN"));
  CHECK_THROWS_WITH(NORMAL1D(0.0, 1.0) *
                        (UNIFORM1D(0.0, 1.0) * std::numeric_limits<double>::infinity() -
                         std::numeric_limits<double>::infinity()),
                    Contains("NaN"));
  prob<double> x = NORMAL1D(0.0, 1.0), y;
  CHECK_THROWS_WITH(
      problock(inputs(x), outputs(y), [&](double& x, double& y) { y = std::sqrt(x); }),
      Contains("NaN"));
  CHECK(y.is_exact()); // unchanged
}

TEST_CASE("a sample count of zero is refused when a value is sampled", "[errors]") {
  ces_test::sampling s(1000);
  ces::config().samples = 0;
  CHECK_THROWS_WITH(UNIFORM1D(0.0, 1.0), Contains("samples = 0"));
  ces::config().samples = 1000;
}

TEST_CASE("raw sample sets are checked", "[errors]") {
  CHECK_THROWS_WITH(prob<double>::from_samples({}), Contains("at least one"));
  CHECK_THROWS_WITH(prob<double>::from_samples({1.0, 2.0}, {1.0}),
                    Contains("1 weights for 2 values"));
  CHECK_THROWS_WITH(prob<double>::from_samples({1.0, 2.0}, {1.0, -1.0}),
                    Contains("weight -1 of value 1"));
  CHECK_THROWS_WITH(prob<double>::from_samples({1.0, nan_value}), Contains("NaN"));
}
