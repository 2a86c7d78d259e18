// Step 2 of tiled lighting (IntersectLightsWithTileMinMax): the light list
// of every lighting tile.
//
//   none      every light in every tile
//   tiles     a light whose influence sphere's screen bound overlaps the tile
//             and whose depth range meets the tile's [z_min, z_max]
//   clusters  as tiles, and its depth range must meet a depth slice a
//             surface of the tile occupies (lighting/tile_bounds.h)
//
// Lights are binned to the tiles their screen bound covers, so the work is
// proportional to lights x tiles touched, never lights x tiles. Lights are
// processed in fixed chunks in parallel and merged in chunk order: every
// list is in ascending light order, the same for any thread count. Distant
// lights are in every non-empty tile's list. The test is conservative: a
// light left out of a tile cannot reach any of its pixels.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <tessera/frame_camera.h>
#include <tessera/shading.h>
#include "core/large_array.h"
#include "lighting/cull_kernels.h"
#include "lighting/kernel_isa.h"
#include "lighting/light_terms.h"
#include "lighting/tile_bounds.h"

namespace tessera {

// The build's working arrays, kept with the lists so that a frame after the
// first allocates nothing (at a million lights the pairs are ~64 MB).
struct LightBinScratch {
  struct Chunk {
    LargeArray<uint32_t> tiles, lights;  // one chunk's (tile, light) pairs, in light order
    LargeArray<uint32_t> per_tile;       // its pairs per tile, then where they go
  };
  std::vector<Chunk> chunks;
  LargeArray<float> z_min, z_max, slice_scale;  // the tile bounds as arrays, for the kernels
  LargeArray<uint32_t> slice_mask;
};

// Storage: LargeArrays (core/large_array.h), huge pages, reused frame to frame.
struct TileLightLists {
  // tiles + 1 entries: the lights of tile t are lights[offsets[t] .. offsets[t+1]).
  // Empty (CullingMode::None): every tile's list is all of `lights`.
  LargeArray<uint32_t> offsets;
  LargeArray<uint32_t> lights;  // indices into LightSet::lights
  LightBinScratch scratch;
  size_t count(int tile) const {
    return offsets.empty() ? lights.size() : offsets[size_t(tile) + 1] - offsets[size_t(tile)];
  }
  const uint32_t* begin(int tile) const {
    return offsets.empty() ? lights.data() : lights.data() + offsets[size_t(tile)];
  }
};

// A sphere bounding where a light can contribute (influence radius; a spot
// light's cone bound when tighter); infinite radius for distant lights.
struct LightBound {
  Vec3 centre;
  float radius;
};
LightBound lightBound(const PreparedLight& light);

// The tiles a light's bound can project to and its view-depth interval;
// nullopt when it cannot be seen. Distant lights: every tile, any depth.
// In float, with margins (lighting/light_rects_kernel.inc); every ISA gives
// the same rect.
std::optional<LightRect> lightTileRect(const PreparedLight& light, const FrameCamera& camera,
                                       const LightingTileGrid& grid,
                                       KernelIsa isa = KernelIsa::Scalar);

// A light is in tile t's list when t is in its rect and t's bounds pass
// its interval: !empty, not hi < z_min, not lo > z_max, and for clusters
// sliceMask(lo, hi) & slice_mask != 0.
// The per-tile tests run in the SIMD kernels of `isa`
// (lighting/light_bins_kernel.inc); every ISA gives the same lists.
TileLightLists buildTileLightLists(const LightSet& lights, const FrameCamera& camera,
                                   const LightingTileGrid& grid,
                                   const std::vector<TileDepthBounds>& bounds, CullingMode mode,
                                   KernelIsa isa = bestKernelIsa());
// The same into `out`, reusing its arrays (a renderer's lists from frame to frame).
void buildTileLightLists(const LightSet& lights, const FrameCamera& camera,
                         const LightingTileGrid& grid, const std::vector<TileDepthBounds>& bounds,
                         CullingMode mode, KernelIsa isa, TileLightLists& out);

}  // namespace tessera
