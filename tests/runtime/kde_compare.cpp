// Check for work on the kernel density estimate (runtime/src/density.cpp): writes what kde1d
// computes on a set of cases (log densities in the body, the far tails, gaps between clusters and
// ties; equal and unequal weights; relative densities; responsibilities; multiply's posterior) to
// a file, or compares against such a file and prints the largest differences (exit status 1 when
// any value differs). The test suite writes and compares within one build (the values are
// deterministic); across builds:
//   build-old/tests/ces_kde_compare write old.bin
//   build/tests/ces_kde_compare compare old.bin
#include <ces/ces.hpp>

#include "core/density.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

struct series {
  std::string name;
  std::vector<double> v;
};

std::vector<series> run() {
  std::vector<series> out;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u01;
  struct set {
    std::string name;
    std::vector<double> v, w;
  };
  std::vector<set> sets;
  for (std::size_t n : {5u, 40u, 1000u, 10000u, 100000u}) {
    set s{"normal" + std::to_string(n), {}, {}};
    for (std::size_t i = 0; i < n; ++i) s.v.push_back(0.7 + std::sqrt(0.3) * n01(rng));
    sets.push_back(s);
    set w{"weighted" + std::to_string(n), s.v, {}};
    for (std::size_t i = 0; i < n; ++i) w.w.push_back(u01(rng) < 0.1 ? 0.0 : u01(rng));
    w.w[0] = 1.0;
    sets.push_back(w);
    set g{"gap" + std::to_string(n), {}, {}};
    for (std::size_t i = 0; i < n; ++i) g.v.push_back((i % 3 ? 0.0 : 20.0) + n01(rng));
    sets.push_back(g);
    set t{"ties" + std::to_string(n), {}, {}};
    for (std::size_t i = 0; i < n; ++i) t.v.push_back(std::round(n01(rng) * 4.0) / 4.0);
    sets.push_back(t);
  }
  sets.push_back({"constant", std::vector<double>(100, 3.0), {}});
  for (const auto& s : sets) {
    const ces::detail::kde1d k(s.v.data(), s.w.empty() ? nullptr : s.w.data(), s.v.size());
    out.push_back({s.name + ".bandwidth", {k.bandwidth(), k.lower(), k.upper()}});
    // Points: prior-like draws, a sweep far beyond both ends, and every sample itself.
    std::vector<double> x;
    for (int i = 0; i < 20000; ++i) x.push_back(3.0 * n01(rng));
    const double span = k.upper() - k.lower();
    for (int i = 0; i <= 4000; ++i) x.push_back(k.lower() - span + 3.0 * span * i / 4000.0);
    x.insert(x.end(), s.v.begin(), s.v.end());
    std::vector<double> l(x.size()), r(x.size());
    k.log_density(x.data(), x.size(), l.data());
    out.push_back({s.name + ".log_density", l});
    const double top = k.relative_density(x.data(), x.size(), r.data());
    r.push_back(top);
    out.push_back({s.name + ".relative_density", r});
    // Only the far tail (every point's binned density is 0): the log-space branch.
    std::vector<double> far{k.lower() - 3.0 * span, k.lower() - 2.0 * span, k.upper() + span};
    std::vector<double> rf(far.size());
    rf.push_back(k.relative_density(far.data(), far.size(), rf.data()));
    out.push_back({s.name + ".relative_far", rf});
    std::vector<double> resp;
    for (double p : {x[0], x[1], k.lower(), k.upper(), s.v[0]}) {
      std::vector<std::uint32_t> cols(k.window_size());
      std::vector<double> rr(k.window_size());
      k.responsibilities(p, cols.data(), rr.data());
      for (std::size_t j = 0; j < cols.size(); ++j) resp.push_back(double(cols[j]) + rr[j]);
    }
    out.push_back({s.name + ".responsibilities", resp});
  }
  // multiply's posterior, the benchmark's case.
  for (std::size_t n : {1000u, 10000u, 100000u}) {
    ces::config().samples = n;
    ces::seed(1);
    const ces::prob<double> prior = ces::NORMAL1D(0.0, 1.0) + 0.0;
    const ces::prob<double> lik = ces::NORMAL1D(0.7, 0.3) + 0.0;
    const ces::prob<double> post = ces::multiply(prior, lik);
    std::vector<double> pv(post.values());
    for (std::size_t i = 0; i < post.size(); ++i) pv.push_back(post.weight(i));
    out.push_back({"multiply" + std::to_string(n), pv});
  }
  return out;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: %s write|compare FILE\n", argv[0]), 2;
  const auto res = run();
  if (std::strcmp(argv[1], "write") == 0) {
    FILE* f = std::fopen(argv[2], "wb");
    for (const auto& s : res) {
      const std::size_t m = s.v.size();
      std::fwrite(&m, sizeof m, 1, f);
      std::fwrite(s.v.data(), sizeof(double), m, f);
    }
    std::fclose(f);
    return 0;
  }
  FILE* f = std::fopen(argv[2], "rb");
  if (!f) return std::perror(argv[2]), 2;
  int status = 0;
  for (const auto& s : res) {
    std::size_t m = 0;
    if (std::fread(&m, sizeof m, 1, f) != 1 || m != s.v.size()) {
      std::printf("%-28s size differs\n", s.name.c_str());
      return 1;
    }
    std::vector<double> old(m);
    if (std::fread(old.data(), sizeof(double), m, f) != m) return 1;
    std::size_t differ = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      if (std::memcmp(&old[i], &s.v[i], sizeof(double)) == 0) continue;
      ++differ;
      const double scale = std::max(std::abs(old[i]), std::abs(s.v[i]));
      const double rel =
          std::isfinite(scale) && scale > 0 ? std::abs(old[i] - s.v[i]) / scale : INFINITY;
      worst = std::max(worst, rel);
    }
    if (differ) status = 1;
    std::printf("%-28s %8zu values, %8zu differ, largest relative difference %.3g\n",
                s.name.c_str(), m, differ, worst);
  }
  return status;
}
