#include "lighting/tile_bounds.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace tessera {
namespace {

// Slices per unit of depth in a tile's range; 0 for a degenerate range.
float sliceScale(const TileDepthBounds& b) {
  const float range = b.z_max - b.z_min;
  return range > 0.0f ? float(kDepthSlices) / range : 0.0f;
}

// Slice of depth z, clamped to [0, 31]. Monotonic in z (a subtraction and a
// multiplication by a positive constant, each rounded monotonically), which
// is what makes clustered culling conservative: a pixel at z in [lo, hi] has
// a slice between those of lo and hi. The pixels' masks and the lights'
// intervals both go through this function with the same scale.
int sliceOf(float z_min, float scale, float z) {
  // Clamped as a float: converting NaN or a huge value to int is undefined.
  const float k = (z - z_min) * scale;
  if (!(k > 0.0f)) return 0;
  return k >= float(kDepthSlices - 1) ? kDepthSlices - 1 : int(k);
}

}  // namespace

uint32_t TileDepthBounds::sliceMask(float lo, float hi) const {
  if (empty() || hi < z_min || lo > z_max) return 0;
  if (!(z_max > z_min)) return ~0u;
  const int a = sliceOf(z_min, slice_scale, std::max(lo, z_min));
  const int b = sliceOf(z_min, slice_scale, std::min(hi, z_max));
  const uint32_t upto_b = b == 31 ? ~0u : ((1u << (b + 1)) - 1u);
  return upto_b & ~((1u << a) - 1u);
}

std::vector<TileDepthBounds> computeTileDepthBounds(const GBuffer& gb,
                                                     const LightingTileGrid& grid) {
  std::vector<TileDepthBounds> bounds(size_t(grid.count()));
  // One task per row of tiles, walking its pixel rows from left to right:
  // each plane is read in runs of a whole image row, which the hardware
  // prefetchers follow, where tile by tile every 16-pixel row segment was a
  // separate miss. The second pass finds the strip (about 250 KB) in cache.
  tbb::parallel_for(0, grid.tiles_y, [&](int ty) {
    const int y0 = ty * grid.tile, y1 = std::min(grid.height, y0 + grid.tile);
    TileDepthBounds* const row = bounds.data() + size_t(ty) * size_t(grid.tiles_x);
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      row[tx].z_min = kInfinity;
      row[tx].z_max = -kInfinity;
    }
    for (int y = y0; y < y1; ++y) {
      const float* const z = gb.view_depth.data() + gb.index(0, y);
      const uint32_t* const vis = gb.visibility.data() + gb.index(0, y);
      for (int tx = 0; tx < grid.tiles_x; ++tx) {
        const int x0 = tx * grid.tile, x1 = std::min(grid.width, x0 + grid.tile);
        float lo = row[tx].z_min, hi = row[tx].z_max;
        for (int x = x0; x < x1; ++x) {  // branch-free: coverage is a select
          const bool covered = isCovered(vis[x]);
          lo = std::min(lo, covered ? z[x] : kInfinity);
          hi = std::max(hi, covered ? z[x] : -kInfinity);
        }
        row[tx].z_min = lo;
        row[tx].z_max = hi;
      }
    }
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      if (row[tx].z_min > row[tx].z_max) {
        row[tx] = TileDepthBounds{};  // empty
      } else {
        row[tx].slice_scale = sliceScale(row[tx]);
      }
    }
    for (int y = y0; y < y1; ++y) {
      const float* const z = gb.view_depth.data() + gb.index(0, y);
      const uint32_t* const vis = gb.visibility.data() + gb.index(0, y);
      for (int tx = 0; tx < grid.tiles_x; ++tx) {
        TileDepthBounds& b = row[tx];
        if (b.empty()) continue;
        const int x0 = tx * grid.tile, x1 = std::min(grid.width, x0 + grid.tile);
        uint32_t mask = b.slice_mask;
        for (int x = x0; x < x1; ++x) {
          if (isCovered(vis[x])) mask |= 1u << sliceOf(b.z_min, b.slice_scale, z[x]);
        }
        b.slice_mask = mask;
      }
    }
  });
  return bounds;
}

}  // namespace tessera
