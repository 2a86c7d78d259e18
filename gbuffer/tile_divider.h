// Pixel coordinate to tile index without an integer division: the binner
// (per triangle) and the light culler (per light) divide by the tile size
// four times per primitive, and a 32-bit division costs ~25 cycles.
#pragma once

#include <cstdint>

#include "gbuffer/limits.h"

namespace tessera::raster {

// n / d for pixel coordinates 0 <= n < 2^16 and 0 < d < 2^16 by a multiply:
// with m = ceil(2^32 / d), n m / 2^32 exceeds n / d by less than
// n / 2^32 < 1 / d, too little to reach the next integer, so the floor is exact.
struct TileDivider {
  uint64_t m;
  explicit TileDivider(int d) : m(((uint64_t(1) << 32) + uint64_t(d) - 1) / uint64_t(d)) {}
  uint32_t operator()(int32_t n) const { return uint32_t((uint64_t(uint32_t(n)) * m) >> 32); }
};
static_assert(kMaxImageSide <= (1 << 16));

}  // namespace tessera::raster
