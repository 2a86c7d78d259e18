#include "gbuffer/bin.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "gbuffer/clip.h"
#include "gbuffer/limits.h"
#include "gbuffer/pass_clock.h"

namespace tessera::raster {

TileGrid::TileGrid(int w, int h, int tile)
    : width(w), height(h), tile_size(tile), tiles_x((w + tile - 1) / tile),
      tiles_y((h + tile - 1) / tile) {}

void BinStats::add(const BinStats& o) {
  triangles_in += o.triangles_in;
  triangles_drawn += o.triangles_drawn;
  triangles_invalid += o.triangles_invalid;
  triangles_culled += o.triangles_culled;
  triangles_degenerate += o.triangles_degenerate;
  triangles_outside += o.triangles_outside;
  triangles_clipped += o.triangles_clipped;
}

namespace {

bool isFiniteClip(const Vec4& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

// Clips, sets up and bins one chunk of primitives.
void binChunk(const FrameGeometry& g, const TileGrid& grid, const ClipPlanes& planes,
              size_t first, size_t last, ChunkBins& bins, BinStats& stats,
              std::vector<uint32_t>& entry_tiles) {
  // Most triangles are one setup in one or two tiles: reserving that much
  // spares the regrowth copies (and their fresh pages) of push_back.
  entry_tiles.clear();
  entry_tiles.reserve(2 * (last - first));
  std::vector<uint32_t> entry_setups;
  entry_setups.reserve(2 * (last - first));
  bins.setups.reserve(last - first);
  for (size_t prim = first; prim < last; ++prim) {
    ++stats.triangles_in;
    const uint32_t* idx = &g.vertices[3 * prim];
    const Vec4 tri[3] = {g.clip[idx[0]], g.clip[idx[1]], g.clip[idx[2]]};
    if (!isFiniteClip(tri[0]) || !isFiniteClip(tri[1]) || !isFiniteClip(tri[2])) {
      ++stats.triangles_invalid;
      continue;
    }
    const unsigned c0 = outcode(planes, tri[0]), c1 = outcode(planes, tri[1]),
                   c2 = outcode(planes, tri[2]);
    if (c0 & c1 & c2) {  // all outside one plane
      ++stats.triangles_outside;
      continue;
    }
    Vec4 poly[kMaxClippedVertices];
    int n = 3;
    if (c0 | c1 | c2) {
      ++stats.triangles_clipped;
      glm::dvec4 exact[3];
      for (int k = 0; k < 3; ++k)
        exact[k] = g.world_to_clip * glm::dvec4(glm::dvec3(g.world_position[idx[k]]), 1.0);
      n = clipTriangle(planes, exact, poly);
    } else {
      std::copy(tri, tri + 3, poly);
    }
    const bool cull = !g.materials[g.material[prim]].double_sided;
    SetupResult last_result = SetupResult::Empty;
    bool drawn = false;
    for (int k = 1; k + 1 < n; ++k) {  // fan triangulation of the clipped polygon
      const Vec4 fan[3] = {poly[0], poly[k], poly[k + 1]};
      TriangleSetup s;
      last_result = setupTriangle(fan, grid.width, grid.height, cull, uint32_t(prim), s);
      if (last_result != SetupResult::Ok) continue;
      drawn = true;
      const uint32_t setup_index = uint32_t(bins.setups.size());
      bins.setups.push_back(s);
      const int tx0 = s.min_x / grid.tile_size, tx1 = s.max_x / grid.tile_size;
      const int ty0 = s.min_y / grid.tile_size, ty1 = s.max_y / grid.tile_size;
      for (int ty = ty0; ty <= ty1; ++ty) {
        for (int tx = tx0; tx <= tx1; ++tx) {
          entry_tiles.push_back(uint32_t(ty * grid.tiles_x + tx));
          entry_setups.push_back(setup_index);
        }
      }
    }
    if (drawn) {
      ++stats.triangles_drawn;
    } else if (last_result == SetupResult::BackFaceCulled) {
      ++stats.triangles_culled;
    } else if (last_result == SetupResult::Degenerate) {
      ++stats.triangles_degenerate;
    } else {
      ++stats.triangles_outside;
    }
  }
  // Counting sort by tile, stable, so each tile keeps the draw order.
  const size_t tiles = size_t(grid.tileCount());
  bins.tile_offsets.assign(tiles + 1, 0);
  for (uint32_t t : entry_tiles) ++bins.tile_offsets[t + 1];
  for (size_t t = 0; t < tiles; ++t) bins.tile_offsets[t + 1] += bins.tile_offsets[t];
  bins.entries.resize(entry_tiles.size());
  std::vector<uint32_t> cursor(bins.tile_offsets.begin(), bins.tile_offsets.end() - 1);
  for (size_t e = 0; e < entry_tiles.size(); ++e) {
    bins.entries[cursor[entry_tiles[e]]++] = entry_setups[e];
  }
}

}  // namespace

BinnedFrame binTriangles(const FrameGeometry& geometry, const TileGrid& grid, PassClock* clock) {
  BinnedFrame frame;
  frame.grid = grid;
  const size_t prims = geometry.primitiveCount();
  const size_t chunk_count = (prims + kTrianglesPerChunk - 1) / kTrianglesPerChunk;
  std::vector<BinStats> chunk_stats;
  const ClipPlanes planes = ClipPlanes::forImage(grid.width, grid.height);
  {
    BusyScope serial(clock);
    frame.chunks.resize(chunk_count);
    chunk_stats.resize(chunk_count);
  }
  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    BusyScope busy(clock);
    std::vector<uint32_t> scratch;
    const size_t first = c * kTrianglesPerChunk;
    const size_t last = std::min(prims, first + kTrianglesPerChunk);
    binChunk(geometry, grid, planes, first, last, frame.chunks[c], chunk_stats[c], scratch);
  });
  BusyScope serial(clock);
  for (const BinStats& s : chunk_stats) frame.stats.add(s);
  return frame;
}

}  // namespace tessera::raster
