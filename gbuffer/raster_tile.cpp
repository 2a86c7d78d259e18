#include "gbuffer/raster_tile.h"

#include <algorithm>

#include "core/isa.h"
#include "gbuffer/limits.h"
#include "gbuffer/raster_kernel.h"
#include "gbuffer/resolve.h"

namespace tessera::raster {

// Each kernel translation unit defines one of these.
#define TESSERA_DECLARE_RASTER_KERNEL(ns)                                                      \
  namespace ns {                                                                               \
  uint64_t rasterTriangles(const TriangleSetup*, const uint32_t*, size_t, const TileRect&,     \
                           float*, uint32_t*, int);                                            \
  }
TESSERA_DECLARE_RASTER_KERNEL(raster_scalar)
#if TESSERA_HAVE_AVX2
TESSERA_DECLARE_RASTER_KERNEL(raster_avx2)
#endif
#if TESSERA_HAVE_AVX512
TESSERA_DECLARE_RASTER_KERNEL(raster_avx512)
#endif
#undef TESSERA_DECLARE_RASTER_KERNEL

std::string_view rasterIsaName(RasterIsa isa) {
  switch (isa) {
    case RasterIsa::Reference: return "reference";
    case RasterIsa::Scalar: return "scalar";
    case RasterIsa::Avx2: return "avx2";
    case RasterIsa::Avx512: return "avx512";
  }
  return "?";
}

// The walks' instruction sets are core/isa.h's; the reference walk is
// portable code.
bool rasterIsaAvailable(RasterIsa isa) {
  switch (isa) {
    case RasterIsa::Reference:
    case RasterIsa::Scalar:
      return true;
    case RasterIsa::Avx2:
      return isaAvailable(Isa::Avx2);
    case RasterIsa::Avx512:
      return isaAvailable(Isa::Avx512);
  }
  return false;
}

RasterIsa bestRasterIsa() {
  switch (bestIsa()) {
    case Isa::Avx512: return RasterIsa::Avx512;
    case Isa::Avx2: return RasterIsa::Avx2;
    case Isa::Scalar: break;
  }
  return RasterIsa::Scalar;
}

uint64_t rasterTrianglesKernel(RasterIsa isa, const TriangleSetup* setups,
                               const uint32_t* entries, size_t count, const TileRect& rect,
                               float* depth, uint32_t* visibility, int width) {
  switch (isa) {
    case RasterIsa::Reference: {
      uint64_t fragments = 0;
      for (size_t k = 0; k < count; ++k) {
        fragments += rasterTriangle(setups[entries[k]], rect, depth, visibility, width);
      }
      return fragments;
    }
#if TESSERA_HAVE_AVX512
    case RasterIsa::Avx512:
      return raster_avx512::rasterTriangles(setups, entries, count, rect, depth, visibility, width);
#endif
#if TESSERA_HAVE_AVX2
    case RasterIsa::Avx2:
      return raster_avx2::rasterTriangles(setups, entries, count, rect, depth, visibility, width);
#endif
    default:
      return raster_scalar::rasterTriangles(setups, entries, count, rect, depth, visibility, width);
  }
}

TileRect tileRect(const TileGrid& grid, int tile) {
  const int tx = tile % grid.tiles_x, ty = tile / grid.tiles_x;
  const int x0 = tx * grid.tile_size, y0 = ty * grid.tile_size;
  return TileRect{x0, y0, std::min(grid.width, x0 + grid.tile_size),
                  std::min(grid.height, y0 + grid.tile_size)};
}

uint64_t rasterTriangle(const TriangleSetup& s, const TileRect& rect, GBuffer& gbuffer) {
  return rasterTriangle(s, rect, gbuffer.depth.data(), gbuffer.visibility.data(), gbuffer.width);
}

namespace {

// The per-pixel reference walk; `accepts(x, y)` is asked after a fragment
// passes the depth test (the cheaper test first; the result is the same).
template <class Accept>
uint64_t walkReference(const TriangleSetup& s, const TileRect& rect, float* depth,
                       uint32_t* visibility, int width, const Accept& accepts) {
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
        if (z > depth[p] && accepts(x, y)) {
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

}  // namespace

uint64_t rasterTriangle(const TriangleSetup& s, const TileRect& rect, float* depth,
                        uint32_t* visibility, int width) {
  return walkReference(s, rect, depth, visibility, width, [](int, int) { return true; });
}

uint64_t rasterMaskedTriangle(const TriangleSetup& s, const TileRect& rect, float* depth,
                              uint32_t* visibility, int width, const AlphaTest& alpha) {
  return walkReference(s, rect, depth, visibility, width,
                       [&alpha](int x, int y) { return alpha.passes(x, y); });
}

void clearTile(const TileRect& rect, GBuffer& gbuffer) {
  for (int y = rect.y0; y < rect.y1; ++y) {
    const size_t row = gbuffer.index(rect.x0, y), n = size_t(rect.x1 - rect.x0);
    std::fill_n(gbuffer.depth.data() + row, n, -1.0f);
    std::fill_n(gbuffer.visibility.data() + row, n, kNoPrimitive);
  }
}

uint64_t rasterTile(const BinnedFrame& frame, int tile, GBuffer& gbuffer, RasterIsa isa,
                    const FrameGeometry* geometry, const FrameCamera* camera) {
  const TileRect rect = tileRect(frame.grid, tile);
  clearTile(rect, gbuffer);
  uint64_t fragments = 0;
  float* const depth = gbuffer.depth.data();
  uint32_t* const visibility = gbuffer.visibility.data();
  if (geometry == nullptr || camera == nullptr || !geometry->has_masked) {
    for (const ChunkBins& chunk : frame.chunks) {
      const uint32_t first = chunk.tile_offsets[tile], last = chunk.tile_offsets[tile + 1];
      if (first == last) continue;
      fragments += rasterTrianglesKernel(isa, chunk.setups, chunk.entries.data() + first,
                                         last - first, rect, depth, visibility, gbuffer.width);
    }
    return fragments;
  }
  // Runs of unmasked triangles go to the kernel as they are; each masked one
  // takes the alpha-tested walk, so draw order is kept.
  AlphaTest alpha(*geometry, *camera);  // this task's own
  for (const ChunkBins& chunk : frame.chunks) {
    const uint32_t first = chunk.tile_offsets[tile], last = chunk.tile_offsets[tile + 1];
    const uint32_t* entries = chunk.entries.data();
    const TriangleSetup* setups = chunk.setups;
    uint32_t k = first;
    while (k < last) {
      uint32_t run = k;
      while (run < last && !alpha.masked(setups[entries[run]].visibility)) ++run;
      if (run > k)
        fragments += rasterTrianglesKernel(isa, setups, entries + k, run - k, rect, depth,
                                           visibility, gbuffer.width);
      for (k = run; k < last && alpha.masked(setups[entries[k]].visibility); ++k) {
        const TriangleSetup& s = setups[entries[k]];
        alpha.prepare(s.visibility);
        fragments += rasterMaskedTriangle(s, rect, depth, visibility, gbuffer.width, alpha);
      }
    }
  }
  return fragments;
}

}  // namespace tessera::raster
