// Private: the bulk normal draw in two halves (draws.cpp), for the Gaussian form (gaussian.cpp),
// which reserves its stream when NORMAL1D is called and draws on it when its samples are read.
// reserve_normal(n) followed by draw_normal_on(s, out, n, mean, sd) is draw_normal(out, n, mean,
// sd), bit for bit, whatever happened in between: the stream is counter-based (random.hpp).
#pragma once

#include <cstddef>

#include "kernels/random.hpp"

namespace ces::detail {

// The blocks a draw_normal of n values reads, reserved now (after the kernel set is chosen, so a
// CES_ISA error leaves the stream where it was).
bulk_stream reserve_normal(std::size_t n);
// The n values of draw_normal on the blocks s that reserve_normal(n) returned.
void draw_normal_on(const bulk_stream& s, double* out, std::size_t n, double mean, double sd);

} // namespace ces::detail
