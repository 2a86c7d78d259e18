// Fixed-point and size limits of the rasterizer, each with its reason.
#pragma once

#include <cstdint>

namespace tessera::raster {

// Sub-pixel precision of vertex positions: 8 bits (1/256 pixel), as Mesa's
// llvmpipe and the D3D/GL conformance suites use.
inline constexpr int kSubpixelBits = 8;
inline constexpr int64_t kSubpixelScale = int64_t(1) << kSubpixelBits;

// Triangles are clipped to a guard band of +-kGuardBandPixels around the
// image centre, so every snapped coordinate fits in 15 + 8 = 23 bits, edge
// deltas in 24 bits and edge-function products in 48 bits: int64 edge
// functions never overflow. The image itself must lie inside the band.
inline constexpr int kGuardBandPixels = 1 << 14;
inline constexpr int kMaxImageSide = 16384;

// Triangles are set up and binned in fixed-size chunks: the chunk order is
// the draw order, so the frame does not depend on the thread count.
inline constexpr int kTrianglesPerChunk = 4096;

}  // namespace tessera::raster
