// The Gaussian form of prob<vector<double>> (gaussian_nd.hpp): each exact rule against its closed
// form (to round-off), the samples it stands for against the eager operations bit for bit, each
// fallback to samples statistically (fixed seed, 5 standard errors from N), and a snapshot of it.
#include "support.hpp"

#include <functional>

using namespace ces;
using ces_test::check_within;
using vec = std::vector<double>;
using mat2 = std::vector<std::vector<double>>;

namespace {

// |a - b| <= tol max(1, |b|), elementwise.
void check_close(const vec& a, const vec& b, double tol = 1e-13) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("element " << i << ": " << a[i] << " against " << b[i]);
    CHECK(std::abs(a[i] - b[i]) <= tol * std::max(1.0, std::abs(b[i])));
  }
}
void check_close(const mat2& a, const mat2& b, double tol = 1e-13) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) check_close(a[i], b[i], tol);
}

// Plain matrix arithmetic on rows, the closed forms' reference.
mat2 mul(const mat2& a, const mat2& b) {
  mat2 c(a.size(), vec(b[0].size(), 0.0));
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b[0].size(); ++j)
      for (std::size_t k = 0; k < b.size(); ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}
mat2 tr(const mat2& a) {
  mat2 t(a[0].size(), vec(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < a[0].size(); ++j) t[j][i] = a[i][j];
  return t;
}
vec mulv(const mat2& a, const vec& v) {
  vec r(a.size(), 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < v.size(); ++j) r[i] += a[i][j] * v[j];
  return r;
}
mat2 add(const mat2& a, const mat2& b, double s = 1.0) {
  mat2 c = a;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < a[0].size(); ++j) c[i][j] += s * b[i][j];
  return c;
}
mat2 inv2(const mat2& a) { // 2 x 2 inverse
  const double det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  return {{a[1][1] / det, -a[0][1] / det}, {-a[1][0] / det, a[0][0] / det}};
}
matrix to_matrix(const mat2& a) {
  vec v;
  for (const auto& r : a) v.insert(v.end(), r.begin(), r.end());
  return matrix(a.size(), a[0].size(), v);
}

const vec m0 = {1.0, -2.0, 0.5};
const mat2 c0 = {{2.0, 0.3, -0.2}, {0.3, 1.0, 0.1}, {-0.2, 0.1, 0.5}};
const mat2 a0 = {{1.0, 0.5, 0.0}, {0.0, 1.0, -0.3}};
const vec b0 = {0.25, -1.0};

// Each result's values (then one more draw: the engine stands where it stood), one seed.
std::vector<std::vector<vec>> run(bool on, const std::function<std::vector<prob<vec>>()>& f) {
  ces_test::sampling s(501, 3); // odd N and d = 3: Box-Muller's last pair is cut
  ces_test::parametric_scope p(on);
  std::vector<std::vector<vec>> out;
  for (const auto& x : f()) out.push_back(x.values());
  out.push_back({UNIFORM1D(0.0, 1.0).values()});
  return out;
}

} // namespace

TEST_CASE("NORMALND is a Gaussian with exact moments", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<vec> x = NORMALND(m0, c0);
  CHECK(form(x) == prob_form::gaussian);
  CHECK(is_gaussian(x));
  CHECK(mean(x) == m0);
  CHECK(covariance(x) == c0);
  CHECK(x.size() == 1000);
  CHECK(!x.is_exact());
  CHECK(x.density() != nullptr);
  // A singular covariance is a Gaussian without a density (as the sampled NORMALND).
  const prob<vec> singular = NORMALND({0.0, 0.0}, {{1.0, 1.0}, {1.0, 1.0}});
  CHECK(is_gaussian(singular));
  CHECK(singular.density() == nullptr);
  ces_test::parametric_scope off(false);
  CHECK(form(NORMALND(m0, c0)) == prob_form::sampled);
}

TEST_CASE("a vector Gaussian's samples are the eager operations' samples, bit for bit",
          "[gaussian]") {
  const auto program = [] {
    const prob<vec> x = NORMALND(m0, c0);
    const prob<vec> w =
        NORMALND({0.0, 0.0, 0.0}, {{0.1, 0.0, 0.0}, {0.0, 0.2, 0.0}, {0.0, 0.0, 0.0}});
    const prob<vec> y = linear_step(to_matrix(a0), x + w, b0);
    const prob<vec> z = linear_step(to_matrix(a0), x - w);
    const prob<vec> u = y + z;
    return std::vector<prob<vec>>{x, w, y, z, u};
  };
  const auto lazy = run(true, program);
  const auto eager = run(false, program);
  REQUIRE(lazy.size() == eager.size());
  for (std::size_t i = 0; i < lazy.size(); ++i) {
    INFO("result " << i);
    CHECK(lazy[i] == eager[i]); // bit for bit, and the engine after them
  }
  // The density of NORMALND is the same in both forms.
  ces_test::sampling s(501, 3);
  const prob<vec> x = NORMALND(m0, c0);
  const double on = (*x.density())(vec{0.3, -1.0, 1.0});
  ces_test::parametric_scope off(false);
  const prob<vec> e = NORMALND(m0, c0);
  CHECK((*e.density())(vec{0.3, -1.0, 1.0}) == on);
}

TEST_CASE("linear steps and sums of vector Gaussians are exact", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<vec> x = NORMALND(m0, c0);
  const prob<vec> y = linear_step(to_matrix(a0), x, b0);
  CHECK(is_gaussian(y));
  vec my = mulv(a0, m0);
  for (std::size_t i = 0; i < my.size(); ++i) my[i] += b0[i];
  check_close(mean(y), my);
  check_close(covariance(y), mul(mul(a0, c0), tr(a0)));
  CHECK(y.density() == nullptr); // a map drops the density, as on samples
  const mat2 q = {{0.5, 0.1}, {0.1, 0.4}};
  const prob<vec> sum = y + NORMALND({1.0, 2.0}, q);
  const prob<vec> diff = y - NORMALND({1.0, 2.0}, q);
  CHECK(is_gaussian(sum));
  CHECK(is_gaussian(diff));
  check_close(mean(sum), {my[0] + 1.0, my[1] + 2.0});
  check_close(mean(diff), {my[0] - 1.0, my[1] - 2.0});
  check_close(covariance(sum), add(covariance(y), q));
  check_close(covariance(diff), add(covariance(y), q));
  // A linear step whose A does not fit is an error.
  CHECK_THROWS_WITH(linear_step(matrix::identity(2), x), Catch::Contains("3 elements"));
  CHECK_THROWS_WITH(linear_step(to_matrix(a0), x, {1.0}), Catch::Contains("b has 1 elements"));
  CHECK_THROWS_WITH(x + NORMALND({0.0}, {{1.0}}), Catch::Contains("one size"));
}

TEST_CASE("multiply of two vector Gaussians is the exact product", "[gaussian]") {
  ces_test::sampling s(1000);
  const vec m1 = {0.5, -1.0}, m2 = {2.0, 0.0};
  const mat2 c1 = {{1.0, 0.4}, {0.4, 2.0}}, c2 = {{0.5, -0.1}, {-0.1, 0.3}};
  const prob<vec> p = multiply(NORMALND(m1, c1), NORMALND(m2, c2));
  CHECK(is_gaussian(p));
  // Information form: C = (C1^-1 + C2^-1)^-1, m = C (C1^-1 m1 + C2^-1 m2).
  const mat2 c = inv2(add(inv2(c1), inv2(c2)));
  const vec i1 = mulv(inv2(c1), m1), i2 = mulv(inv2(c2), m2);
  check_close(covariance(p), c, 1e-12);
  check_close(mean(p), mulv(c, {i1[0] + i2[0], i1[1] + i2[1]}), 1e-12);
  CHECK(p.density() != nullptr);
}

TEST_CASE("normal_likelihood_nd is the Kalman update on a vector Gaussian, a likelihood otherwise",
          "[gaussian][statistics]") {
  const std::size_t n = 100000;
  ces_test::sampling s(n);
  const mat2 h = {{1.0, 0.0, 0.5}, {0.0, 2.0, 0.0}};
  const mat2 r = {{0.3, 0.05}, {0.05, 0.2}};
  const vec z = {1.5, -3.0};
  const normal_likelihood_nd f(z, to_matrix(h), to_matrix(r));
  double log_ev = 0.0;
  const prob<vec> post = multiply(NORMALND(m0, c0), f, &log_ev);
  CHECK(is_gaussian(post));
  // The closed form: S = H C H^T + R, K = C H^T S^-1.
  const mat2 s_mat = add(mul(mul(h, c0), tr(h)), r);
  const mat2 k = mul(mul(c0, tr(h)), inv2(s_mat));
  const vec hm = mulv(h, m0);
  const vec innov = {z[0] - hm[0], z[1] - hm[1]};
  vec m = m0;
  const vec dk = mulv(k, innov);
  for (std::size_t i = 0; i < 3; ++i) m[i] += dk[i];
  check_close(mean(post), m, 1e-12);
  check_close(covariance(post), add(c0, mul(mul(k, h), c0), -1.0), 1e-12);
  const mat2 si = inv2(s_mat);
  const vec sv = mulv(si, innov);
  const double det = s_mat[0][0] * s_mat[1][1] - s_mat[0][1] * s_mat[1][0];
  const double expected =
      -std::log(2.0 * M_PI) - 0.5 * std::log(det) - 0.5 * (innov[0] * sv[0] + innov[1] * sv[1]);
  CHECK(std::abs(log_ev - expected) <= 1e-12 * std::abs(expected));
  // The likelihood's value is N(z; H v, R).
  const vec v = {0.2, -1.1, 0.7};
  const vec hv = mulv(h, v);
  const vec e = {z[0] - hv[0], z[1] - hv[1]};
  const vec re = mulv(inv2(r), e);
  const double det_r = r[0][0] * r[1][1] - r[0][1] * r[1][0];
  const double lik =
      std::exp(-std::log(2.0 * M_PI) - 0.5 * std::log(det_r) - 0.5 * (e[0] * re[0] + e[1] * re[1]));
  CHECK(std::abs(f(v) - lik) <= 1e-13 * lik);
  // On samples it reweights them: the posterior's mean within 5 standard errors of the exact one.
  ces_test::parametric_scope off(false);
  const prob<vec> sampled = multiply(NORMALND(m0, c0), f);
  CHECK(form(sampled) == prob_form::sampled);
  const vec ms = mean(sampled);
  const mat2 cp = covariance(post);
  for (std::size_t i = 0; i < 3; ++i)
    check_within(ms[i], m[i], std::sqrt(cp[i][i] / double(n)) * 2.0);
  CHECK_THROWS_WITH(normal_likelihood_nd(z, to_matrix(h), matrix::identity(3)),
                    Catch::Contains("R is 3 x 3"));
  CHECK_THROWS_WITH(normal_likelihood_nd(z, to_matrix(h), to_matrix({{1.0, 2.0}, {2.0, 1.0}})),
                    Catch::Contains("not positive definite"));
}

TEST_CASE("vector operations without a Gaussian operand work on the values",
          "[gaussian][statistics]") {
  const std::size_t n = 100000;
  ces_test::sampling s(n);
  // Exact atoms stay exact through a linear step: each atom mapped.
  const prob<vec> atoms = {{vec{1.0, 2.0, 3.0}, 0.25}, {vec{0.0, -1.0, 1.0}, 0.75}};
  const prob<vec> mapped = linear_step(to_matrix(a0), atoms, b0);
  CHECK(mapped.is_exact());
  CHECK(mean(mapped) == vec{0.25 * (1.0 + 1.0 + 0.25) + 0.75 * (0.0 - 0.5 + 0.25),
                            0.25 * (2.0 - 0.9 - 1.0) + 0.75 * (-1.0 - 0.3 - 1.0)});
  // Samples: a linear map of the sampled NORMALND, and a sum of samples, against the closed form.
  ces_test::parametric_scope off(false);
  const prob<vec> x = NORMALND(m0, c0);
  const prob<vec> y =
      linear_step(to_matrix(a0), x, b0) + NORMALND({1.0, 2.0}, {{0.5, 0.1}, {0.1, 0.4}});
  CHECK(form(y) == prob_form::sampled);
  const mat2 cy = add(mul(mul(a0, c0), tr(a0)), {{0.5, 0.1}, {0.1, 0.4}});
  vec my = mulv(a0, m0);
  const vec got = mean(y);
  const mat2 got_c = covariance(y);
  for (std::size_t i = 0; i < 2; ++i) {
    check_within(got[i], my[i] + b0[i] + (i == 0 ? 1.0 : 2.0), std::sqrt(cy[i][i] / double(n)));
    for (std::size_t j = 0; j < 2; ++j)
      check_within(got_c[i][j], cy[i][j],
                   std::sqrt((cy[i][i] * cy[j][j] + cy[i][j] * cy[i][j]) / double(n)));
  }
  // A Gaussian times samples: the sampled rule (x's samples by y's density).
  ces_test::parametric_scope on(true);
  const prob<vec> g = NORMALND({0.0, 0.0}, {{1.0, 0.0}, {0.0, 1.0}});
  const prob<vec> prod = multiply(g, prob<vec>(y));
  CHECK(form(prod) == prob_form::sampled);
}

TEST_CASE("a vector Gaussian is saved and restored by a snapshot", "[gaussian]") {
  ces_test::sampling s(200);
  using io = detail::snapshot_io<prob<vec>>;
  for (const prob<vec>& x : {NORMALND(m0, c0), linear_step(to_matrix(a0), NORMALND(m0, c0), b0)}) {
    std::string out;
    REQUIRE(io::save(&x, out));
    prob<vec> back;
    std::string_view in = out;
    io::load(&back, in);
    CHECK(in.empty());
    CHECK(is_gaussian(back));
    CHECK(mean(back) == mean(x));
    CHECK(covariance(back) == covariance(x));
    CHECK(back.values() == x.values());
    CHECK((back.density() != nullptr) == (x.density() != nullptr));
    if (x.density()) CHECK((*back.density())(m0) == (*x.density())(m0));
  }
}
