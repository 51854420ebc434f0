// Private: the engine's blocks by Random123's ARS-7 on AES-NI (ars_aesni.cpp, the only file
// compiled with -maes; called only when the CPU has AES-NI, random.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace ces::detail::aesni {

#if defined(__x86_64__)
// out[4i, 4i + 4) = block first + i under key: ARS-7 of the 128-bit counters 2(first + i) and
// 2(first + i) + 1, each giving two words (low word first).
void blocks(std::uint64_t key, std::uint64_t first, std::size_t count, std::uint64_t* out);
#else
// Other CPUs use Philox (random.hpp): never called.
inline void blocks(std::uint64_t, std::uint64_t, std::size_t, std::uint64_t*) {}
#endif

} // namespace ces::detail::aesni
