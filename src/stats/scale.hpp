#pragma once
// The tests are invariant under x -> a x, but their intermediate terms are not: squared
// variances overflow from |x| ~ 1e77 (yuen's and lincon's Welch df) and reciprocal variances
// underflow. Data far from 1 are therefore multiplied by a power of two before computing and
// the scale-dependent results multiplied back. A power of two is exact in binary floating
// point, so every statistic of the scaled data equals the unscaled one bit for bit wherever
// the unscaled computation does not overflow, and data of ordinary size are not touched at
// all: the WRS2 agreement to the last bits is kept. (Centring is not needed for that: after
// scaling the largest |x| is about 1, and a spread that doubles can represent cannot make
// these terms overflow or underflow.)
#include <vector>

#include "stats/stats.hpp"

namespace efference::stats::detail {

// k such that max |x| * 2^k lies in [0.5, 1), or 0 when max |x| lies within 2^-128..2^128
// (where x^4, the largest power the tests form, stays a normal double).
int rescale_exponent(const std::vector<Sample>& groups);
std::vector<Sample> rescaled(const std::vector<Sample>& groups, int k);
// Back to the caller's units: locations times 2^-k, variances times 2^-2k.
void unscale(GroupSummary& g, int k);

}  // namespace efference::stats::detail
