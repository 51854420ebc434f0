// 64-bit FNV-1a (private to the runtime). The offset basis is a parameter: weight files'
// checksums start from the standard basis, a shipped approximator's initial parameters from a
// seed-mixed one (learn/evaluation.cpp); stored checksums and trained weights depend on both, so
// neither constant may change.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ces::detail {

inline constexpr std::uint64_t fnv1a64_basis = 0xcbf29ce484222325ULL; // 14695981039346656037
inline constexpr std::uint64_t fnv1a64_prime = 0x100000001b3ULL;      // 1099511628211

// Folds n bytes into the hash h.
inline std::uint64_t fnv1a64_bytes(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < n; ++k) h = (h ^ p[k]) * fnv1a64_prime;
  return h;
}

} // namespace ces::detail
