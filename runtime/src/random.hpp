// Private: the engine itself, for the compiled parts of the runtime that draw in bulk.
#pragma once
#include <random>

namespace ces::detail {
std::mt19937_64& engine();
} // namespace ces::detail
