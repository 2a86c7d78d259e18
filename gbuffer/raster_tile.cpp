#include "gbuffer/raster_tile.h"

#include <algorithm>

#include "gbuffer/limits.h"

namespace tessera::raster {

TileRect tileRect(const TileGrid& grid, int tile) {
  const int tx = tile % grid.tiles_x, ty = tile / grid.tiles_x;
  const int x0 = tx * grid.tile_size, y0 = ty * grid.tile_size;
  return TileRect{x0, y0, std::min(grid.width, x0 + grid.tile_size),
                  std::min(grid.height, y0 + grid.tile_size)};
}

uint64_t rasterTriangle(const TriangleSetup& s, const TileRect& rect, GBuffer& gbuffer) {
  const int x_begin = std::max(s.min_x, rect.x0), x_end = std::min(s.max_x + 1, rect.x1);
  const int y_begin = std::max(s.min_y, rect.y0), y_end = std::min(s.max_y + 1, rect.y1);
  if (x_begin >= x_end || y_begin >= y_end) return 0;

  // Edge i runs from vertex i to vertex i+1. E is evaluated exactly at the
  // first pixel centre and stepped by its integer gradient.
  int64_t row_e[3], step_x[3], step_y[3];
  const int64_t cx = int64_t(x_begin) * kSubpixelScale + kSubpixelScale / 2;
  const int64_t cy = int64_t(y_begin) * kSubpixelScale + kSubpixelScale / 2;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int64_t dx = int64_t(s.x[j]) - s.x[i], dy = int64_t(s.y[j]) - s.y[i];
    row_e[i] = dx * (cy - s.y[i]) - dy * (cx - s.x[i]) + s.bias[i];
    step_x[i] = -dy * kSubpixelScale;
    step_y[i] = dx * kSubpixelScale;
  }

  const int width = gbuffer.width;
  float* depth = gbuffer.depth.data();
  uint32_t* visibility = gbuffer.visibility.data();
  uint64_t fragments = 0;
  for (int y = y_begin; y < y_end; ++y) {
    int64_t e0 = row_e[0], e1 = row_e[1], e2 = row_e[2];
    const float dy = float(y) + 0.5f - s.y0f;
    const size_t row = size_t(y) * size_t(width);
    for (int x = x_begin; x < x_end; ++x) {
      if ((e0 | e1 | e2) >= 0) {  // all three non-negative
        ++fragments;
        const float z = s.depth0 + s.depth_dx * (float(x) + 0.5f - s.x0f) + s.depth_dy * dy;
        const size_t p = row + size_t(x);
        if (z > depth[p]) {
          depth[p] = z;
          visibility[p] = s.visibility;
        }
      }
      e0 += step_x[0];
      e1 += step_x[1];
      e2 += step_x[2];
    }
    for (int i = 0; i < 3; ++i) row_e[i] += step_y[i];
  }
  return fragments;
}

uint64_t rasterTile(const BinnedFrame& frame, int tile, GBuffer& gbuffer) {
  const TileRect rect = tileRect(frame.grid, tile);
  uint64_t fragments = 0;
  for (const ChunkBins& chunk : frame.chunks) {
    for (uint32_t e = chunk.tile_offsets[tile]; e < chunk.tile_offsets[tile + 1]; ++e) {
      fragments += rasterTriangle(chunk.setups[chunk.entries[e]], rect, gbuffer);
    }
  }
  return fragments;
}

}  // namespace tessera::raster
