// The worked examples of the paper's §2, written in plain C++ against the CES runtime. The
// problocks are written with the engine's function exactly as cesc emits them.
#include <ces/ces.hpp>

#include <fmt/core.h>
#include <fmt/format.h>

namespace {
void run() {
  using namespace ces;

  // §2.1: conversion to a plain value is the expectation.
  prob<double> e = {{1, 0.3}, {2, 0.7}};
  double y_plain = e;
  fmt::print("expectation of {{{{1, 0.3}}, {{2, 0.7}}}}:          {}\n", y_plain);

  // §2.2: type-I and type-II multiplication.
  prob<int> x = {{1, 0.2}, {2, 0.8}};
  prob<int> y = {{1, 0.5}, {2, 0.5}};
  fmt::print("type-I  x * y:                           {}\n", x * y);
  fmt::print("type-II multiply(x, y):                  {}\n", multiply(x, y));

  // §2.3: the problock. The paper's stated result needs `x < 3.5` (docs/paper-errata.md).
  prob<int> a = {{3, 0.4}, {4, 0.6}};
  prob<int> b = {{6, 0.2}, {7, 0.8}};
  prob<int> z;
  problock(inputs(a, b), outputs(z), [&](int& a, int& b, int& z) {
    if (a < 3.5)
      z = 0;
    else
      z = b;
  });
  fmt::print("problock (x, y; z) {{ if (x < 3.5) ... }}: {}\n", z);

  // §2.3: dependence inside a problock, independence outside.
  prob<int> d = {{10, 0.4}, {20, 0.6}};
  prob<int> inside;
  problock(inputs(d), outputs(inside), [&](int& d, int& inside) {
    inside = d;
    inside = inside - d;
  });
  fmt::print("y = x; y = y - x; inside a problock:     {}\n", inside);
  prob<int> outside = d;
  outside = outside - d;
  fmt::print("the same statements outside:             {}\n", outside);

  // §2.4: sampled values.
  prob<double> u = UNIFORM1D(0.0, 1.0);
  prob<double> n = NORMAL1D(0.0, 1.0);
  prob<double> s = u + n;
  fmt::print("UNIFORM1D(0, 1) + NORMAL1D(0, 1):        {}\n", s);
}
} // namespace

int main() {
  try {
    run();
    return 0;
  } catch (const ces::error& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
}
