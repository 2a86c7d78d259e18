#include "lighting/tile_bounds.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "core/large_array.h"
#include "lighting/cull_kernels.h"

namespace tessera {

namespace {

// Slices per unit of depth in a tile's range; 0 for a degenerate range.
float sliceScale(const TileDepthBounds& b) {
  const float range = b.z_max - b.z_min;
  return range > 0.0f ? float(kDepthSlices) / range : 0.0f;
}

// A tile whose pixels' depths span [z_min, z_max]: empty when z_min > z_max.
TileDepthBounds rangeBounds(float z_min, float z_max) {
  if (z_min > z_max) return TileDepthBounds{};
  TileDepthBounds b;
  b.z_min = z_min;
  b.z_max = z_max;
  b.slice_scale = sliceScale(b);
  return b;
}

constexpr int kWidestVector = 16;  // lanes: the column arrays are padded to it

}  // namespace

std::vector<TileDepthBounds> computeTileDepthBounds(const GBuffer& gb,
                                                     const LightingTileGrid& grid,
                                                     KernelIsa isa, bool slice_masks) {
  std::vector<TileDepthBounds> bounds;
  computeTileDepthBounds(gb, grid, isa, slice_masks, bounds);
  return bounds;
}

void computeTileDepthBounds(const GBuffer& gb, const LightingTileGrid& grid, KernelIsa isa,
                            bool slice_masks, std::vector<TileDepthBounds>& bounds) {
  bounds.resize(size_t(grid.count()));  // every entry is written below
  const CullKernels& kernel = cullKernels(isa);
  const int padded = (grid.width + kWidestVector - 1) / kWidestVector * kWidestVector;
  // One task per strip of one tile row. The kernels walk it row by row
  // (whole image rows: the hardware prefetchers follow them), keeping one
  // accumulator per column; the tiles then reduce their columns. The slice
  // pass finds the strip (about 250 KB at 1080p) still in cache.
  tbb::parallel_for(0, grid.tiles_y, [&](int ty) {
    const int y0 = ty * grid.tile, rows = std::min(grid.height, y0 + grid.tile) - y0;
    const float* const depth = gb.view_depth.data() + gb.index(0, y0);
    const uint32_t* const vis = gb.visibility.data() + gb.index(0, y0);
    const size_t stride = size_t(gb.width);
    TileDepthBounds* const row = bounds.data() + size_t(ty) * size_t(grid.tiles_x);

    // The thread's column accumulators, kept from row to row and frame to
    // frame (a steady frame allocates nothing).
    constexpr auto kScratch = large::Accounting::Scratch;
    thread_local LargeArray<float> lo(kScratch), hi(kScratch), col_min(kScratch),
        col_scale(kScratch);
    thread_local LargeArray<uint32_t> mask(kScratch);
    lo.assign(size_t(padded), kInfinity);
    hi.assign(size_t(padded), -kInfinity);
    kernel.depth_columns(depth, vis, stride, grid.width, rows, kNoPrimitive, lo.data(),
                         hi.data());
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      const int x0 = tx * grid.tile, x1 = std::min(grid.width, x0 + grid.tile);
      float z_min = kInfinity, z_max = -kInfinity;
      for (int x = x0; x < x1; ++x) {
        z_min = std::min(z_min, lo[size_t(x)]);
        z_max = std::max(z_max, hi[size_t(x)]);
      }
      row[tx] = rangeBounds(z_min, z_max);
      if (!slice_masks && !row[tx].empty()) row[tx].slice_mask = ~0u;
    }
    if (!slice_masks) return;

    // Each column gets its tile's z_min and scale (0 and 0 for an empty
    // tile, whose pixels set no bit unless covered with a NaN depth, which
    // sets bit 0 as in the reference); the padding columns get 0 too.
    col_min.assign(size_t(padded), 0.0f);
    col_scale.assign(size_t(padded), 0.0f);
    mask.assign(size_t(padded), 0u);
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      const int x0 = tx * grid.tile, x1 = std::min(grid.width, x0 + grid.tile);
      std::fill(col_min.data() + x0, col_min.data() + x1, row[tx].z_min);
      std::fill(col_scale.data() + x0, col_scale.data() + x1, row[tx].slice_scale);
    }
    kernel.slice_columns(depth, vis, stride, grid.width, rows, kNoPrimitive, col_min.data(),
                         col_scale.data(), mask.data());
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      const int x0 = tx * grid.tile, x1 = std::min(grid.width, x0 + grid.tile);
      uint32_t m = 0;
      for (int x = x0; x < x1; ++x) m |= mask[size_t(x)];
      row[tx].slice_mask = m;
    }
  });
}

std::vector<TileDepthBounds> computeTileDepthBoundsReference(const GBuffer& gb,
                                                              const LightingTileGrid& grid) {
  std::vector<TileDepthBounds> bounds(size_t(grid.count()));
  for (int ty = 0; ty < grid.tiles_y; ++ty) {
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      const int x0 = tx * grid.tile, x1 = std::min(grid.width, x0 + grid.tile);
      const int y0 = ty * grid.tile, y1 = std::min(grid.height, y0 + grid.tile);
      float z_min = kInfinity, z_max = -kInfinity;
      for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
          const size_t p = gb.index(x, y);
          if (!isCovered(gb.visibility[p])) continue;
          z_min = std::min(z_min, gb.view_depth[p]);
          z_max = std::max(z_max, gb.view_depth[p]);
        }
      }
      TileDepthBounds& b = bounds[size_t(ty) * size_t(grid.tiles_x) + size_t(tx)];
      b = rangeBounds(z_min, z_max);
      for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
          const size_t p = gb.index(x, y);
          if (isCovered(gb.visibility[p])) {
            const float z = gb.view_depth[p];
            b.slice_mask |= 1u << TileDepthBounds::sliceOf(b.z_min, b.slice_scale, z);
          }
        }
      }
    }
  }
  return bounds;
}

}  // namespace tessera
