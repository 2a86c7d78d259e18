// Step 1 of tiled lighting (Lauritzen's ComputeZBounds): per lighting tile,
// the view-depth range of the surfaces it shows, and for clustered culling a
// 32-slice occupancy mask of that range (the "2.5D" depth mask: a light is
// shaded in a tile only if its depth range meets a slice a surface occupies).
#pragma once

#include <cstdint>
#include <vector>

#include <tessera/gbuffer.h>
#include "lighting/kernel_isa.h"

namespace tessera {

inline constexpr int kDepthSlices = 32;

struct LightingTileGrid {
  int width = 0, height = 0, tile = 16;
  int tiles_x = 0, tiles_y = 0;
  LightingTileGrid() = default;
  LightingTileGrid(int w, int h, int t)
      : width(w), height(h), tile(t), tiles_x((w + t - 1) / t), tiles_y((h + t - 1) / t) {}
  int count() const { return tiles_x * tiles_y; }
};

struct TileDepthBounds {
  float z_min = 0.0f, z_max = -1.0f;  // view depth; z_min > z_max: the tile shows nothing
  uint32_t slice_mask = 0;            // bit k: a surface in [z_min + k w, z_min + (k+1) w)
  float slice_scale = 0.0f;           // 1 / w = 32 / (z_max - z_min); 0 for a degenerate range
  bool empty() const { return z_min > z_max; }
  // The slices a depth interval [lo, hi] touches (all 32 for a degenerate range).
  // The binning kernel (lighting/light_bins_kernel.inc) repeats it lane by
  // lane.
  uint32_t sliceMask(float lo, float hi) const {
    if (empty() || hi < z_min || lo > z_max) return 0u;
    if (!(z_max > z_min)) return ~0u;
    const int a = sliceOf(z_min, slice_scale, lo > z_min ? lo : z_min);
    const int b = sliceOf(z_min, slice_scale, hi < z_max ? hi : z_max);
    return (~0u >> (kDepthSlices - 1 - b)) & (~0u << a);  // bits a..b
  }

  // Slice of depth z in a range starting at z_min, clamped to [0, 31].
  // Monotonic in z (a subtraction and a multiplication by a positive
  // constant, each rounded monotonically), which is what makes clustered
  // culling conservative: a pixel at z in [lo, hi] has a slice between those
  // of lo and hi. The pixels' masks and the lights' intervals both go
  // through this function (the kernels through its vector form) with the
  // same scale.
  static int sliceOf(float z_min, float scale, float z) {
    const float k = (z - z_min) * scale;
    // Clamped as a float (NaN to 0): converting NaN or a huge value to int
    // is undefined.
    const float clamped = k > 0.0f ? k : 0.0f;
    return int(clamped < float(kDepthSlices - 1) ? clamped : float(kDepthSlices - 1));
  }
};

// In parallel over strips of tile rows, the per-pixel work in the SIMD
// kernels of `isa` (lighting/tile_bounds_kernel.inc). Without slice masks
// (only clustered culling reads them) every non-empty tile's slice_mask is
// ~0u: any slice may hold a surface, which is conservative.
std::vector<TileDepthBounds> computeTileDepthBounds(const GBuffer& gbuffer,
                                                     const LightingTileGrid& grid,
                                                     KernelIsa isa = bestKernelIsa(),
                                                     bool slice_masks = true);
// The same into `bounds`, reusing its storage.
void computeTileDepthBounds(const GBuffer& gbuffer, const LightingTileGrid& grid, KernelIsa isa,
                            bool slice_masks, std::vector<TileDepthBounds>& bounds);

// The reference the kernels must equal bit for bit: tile by tile, pixel by
// pixel, scalar. For tests.
std::vector<TileDepthBounds> computeTileDepthBoundsReference(const GBuffer& gbuffer,
                                                              const LightingTileGrid& grid);

}  // namespace tessera
