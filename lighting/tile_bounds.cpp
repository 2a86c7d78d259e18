#include "lighting/tile_bounds.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace tessera {
namespace {

// Slice of depth z in a tile's range, clamped to [0, 31].
int sliceOf(const TileDepthBounds& b, float z) {
  const float range = b.z_max - b.z_min;
  if (!(range > 0.0f)) return 0;
  // Clamped as a float: converting NaN or a huge value to int is undefined.
  const float k = (z - b.z_min) / range * kDepthSlices;
  if (!(k > 0.0f)) return 0;
  return k >= float(kDepthSlices - 1) ? kDepthSlices - 1 : int(k);
}

}  // namespace

uint32_t TileDepthBounds::sliceMask(float lo, float hi) const {
  if (empty() || hi < z_min || lo > z_max) return 0;
  if (!(z_max > z_min)) return ~0u;
  const int a = sliceOf(*this, std::max(lo, z_min)), b = sliceOf(*this, std::min(hi, z_max));
  const uint32_t upto_b = b == 31 ? ~0u : ((1u << (b + 1)) - 1u);
  return upto_b & ~((1u << a) - 1u);
}

std::vector<TileDepthBounds> computeTileDepthBounds(const GBuffer& gb,
                                                     const LightingTileGrid& grid) {
  std::vector<TileDepthBounds> bounds(size_t(grid.count()));
  tbb::parallel_for(0, grid.count(), [&](int t) {
    const int x0 = (t % grid.tiles_x) * grid.tile, y0 = (t / grid.tiles_x) * grid.tile;
    const int x1 = std::min(grid.width, x0 + grid.tile), y1 = std::min(grid.height, y0 + grid.tile);
    TileDepthBounds b;
    b.z_min = kInfinity;
    b.z_max = -kInfinity;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const size_t p = gb.index(x, y);
        if (!isCovered(gb.visibility[p])) continue;
        b.z_min = std::min(b.z_min, gb.view_depth[p]);
        b.z_max = std::max(b.z_max, gb.view_depth[p]);
      }
    }
    if (b.z_min > b.z_max) {
      bounds[size_t(t)] = TileDepthBounds{};  // empty
      return;
    }
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const size_t p = gb.index(x, y);
        if (isCovered(gb.visibility[p])) b.slice_mask |= 1u << sliceOf(b, gb.view_depth[p]);
      }
    }
    bounds[size_t(t)] = b;
  });
  return bounds;
}

}  // namespace tessera
