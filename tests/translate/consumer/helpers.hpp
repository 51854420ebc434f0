#pragma once
#include <vector>
// A plain C++ helper the CES program calls inside a problock body.
int count_steps(const std::vector<double>& path, double step);
