// ictinus/core/hash.hpp: small deterministic integer hashes for seeded sampling
// (ray directions, Poisson darts, random line-search directions): the same
// numbers on every platform and compiler, unlike <random>'s distributions.
#pragma once

#include <cstdint>

namespace ictinus {

// Chris Wellons' lowbias32 (hash-prospector): a 32-bit mix with low bias.
inline std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// The top 24 bits of `bits` as a float in [0, 1).
inline float unit_float(std::uint32_t bits) { return float(bits >> 8) * (1.0f / 16777216.0f); }

}  // namespace ictinus
