#include "helpers.hpp"
int count_steps(const std::vector<double>& path, double step) {
  double total = 0;
  for (double d : path) total += d;
  int n = 0;
  while (total > 0) {
    total -= step;
    ++n;
  }
  return n;
}
