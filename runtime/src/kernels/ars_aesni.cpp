// The engine's blocks by ARS-7 on AES-NI (see ars_aesni.hpp and random.hpp). Random123's ARS
// functions are static inline: nothing compiled here for AES-NI is shared with another file.
#include "ars_aesni.hpp"

#include <Random123/ars.h>

namespace ces::detail::aesni {

void blocks(std::uint64_t key, std::uint64_t first, std::size_t count, std::uint64_t* out) {
  ars1xm128i_key_t k;
  k.v[0].m = _mm_set_epi64x(0, static_cast<long long>(key));
  for (std::size_t i = 0; i < 2 * count; ++i) {
    const unsigned __int128 counter = static_cast<unsigned __int128>(first) * 2 + i;
    ars1xm128i_ctr_t c;
    c.v[0].m = _mm_set_epi64x(static_cast<long long>(counter >> 64),
                              static_cast<long long>(static_cast<std::uint64_t>(counter)));
    const ars1xm128i_ctr_t r = ars1xm128i_R(7, c, k);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * i), r.v[0].m);
  }
}

} // namespace ces::detail::aesni
