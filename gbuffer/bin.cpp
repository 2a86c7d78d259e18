#include "gbuffer/bin.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/check.h"
#include "gbuffer/clip.h"
#include "gbuffer/limits.h"
#include "gbuffer/pass_clock.h"
#include "gbuffer/tile_divider.h"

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


// The tiles a set-up triangle's pixel box touches.
struct TileSpan {
  uint32_t x0, y0, x1, y1;  // inclusive
};
inline TileSpan tileSpan(const TriangleSetup& s, const TileDivider& div) {
  return TileSpan{div(s.min_x), div(s.min_y), div(s.max_x), div(s.max_y)};
}

// Clips, sets up and bins one chunk of primitives, in two passes over it
// (llvmpipe bins into linked command blocks; a chunk here is a CSR matrix):
// set up every triangle and count its tiles, then place each setup's index
// in its tiles' lists. Counting first means no (tile, setup) pair array and
// no sort: the writes go straight to their final place, in draw order.
// Outcodes and snapped positions of vertices [first, last).
void snapVertices(const FrameGeometry& g, const TileGrid& grid, const ClipPlanes& planes,
                  size_t first, size_t last, BinnedFrame& frame) {
  const float gx = planes.planes[2].w, gy = planes.planes[4].w;
  for (size_t i = first; i < last; ++i) {
    const Vec4& v = g.clip[i];
    uint8_t code = BinnedFrame::kNonFiniteVertex;
    if (isFiniteClip(v)) code = uint8_t(imageOutcode(gx, gy, v));
    frame.vertex_codes[i] = code;
    if (code == 0) frame.snapped[i] = snapVertex(v, grid.width, grid.height);
  }
}

void binChunk(const FrameGeometry& g, const TileGrid& grid, const ClipPlanes& planes,
              const TileDivider& div, const BinnedFrame& frame, SetupStore& store,
              size_t first, size_t last, ChunkBins& bins, BinStats& stats) {
  const uint8_t* const codes = frame.vertex_codes.data();
  const SnappedVertex* const snapped = frame.snapped.data();
  const size_t tiles = size_t(grid.tileCount());
  const uint32_t tiles_x = uint32_t(grid.tiles_x);
  // The chunk's setups, made here (in cache for pass 2), then copied to the
  // store: the thread's own, kept from chunk to chunk and frame to frame.
  thread_local LargeArray<TriangleSetup> setups_made(large::Accounting::Scratch);
  LargeArray<TriangleSetup>& made = setups_made;
  made.clear();
  made.reserve(last - first);
  // count[t] of tile t lives in tile_offsets[t + 2]: after the prefix sum
  // tile_offsets[t + 1] is where tile t starts, the write cursor of pass 2,
  // which leaves it where tile t ends, i.e. where tile t + 1 starts.
  bins.tile_offsets.assign(tiles + 2, 0);
  uint32_t* const count = bins.tile_offsets.data() + 2;
  size_t entry_count = 0;

  // Pass 1: clip, set up, count.
  for (size_t prim = first; prim < last; ++prim) {
    const uint32_t* idx = &g.vertices[3 * prim];
    const unsigned c0 = codes[idx[0]], c1 = codes[idx[1]], c2 = codes[idx[2]];
    if ((c0 | c1 | c2) & BinnedFrame::kNonFiniteVertex) {
      ++stats.triangles_invalid;
      continue;
    }
    if (c0 & c1 & c2) {  // all outside one plane
      ++stats.triangles_outside;
      continue;
    }
    const bool cull = !g.materials[g.material[prim]].double_sided;
    if ((c0 | c1 | c2) == 0) {  // the common case: inside every plane, one setup
      const SnappedVertex tri[3] = {snapped[idx[0]], snapped[idx[1]], snapped[idx[2]]};
      TriangleSetup s;
      const SetupResult r = setupSnapped(tri, grid.width, grid.height, cull, uint32_t(prim), s);
      if (r != SetupResult::Ok) {
        ++(r == SetupResult::BackFaceCulled ? stats.triangles_culled
           : r == SetupResult::Degenerate   ? stats.triangles_degenerate
                                            : stats.triangles_outside);
        continue;
      }
      ++stats.triangles_drawn;
      made.push_back(s);
      const TileSpan span = tileSpan(s, div);
      if (span.x0 == span.x1 && span.y0 == span.y1) {  // most triangles: one tile
        ++count[span.y0 * tiles_x + span.x0];
        ++entry_count;
        continue;
      }
      for (uint32_t ty = span.y0; ty <= span.y1; ++ty)
        for (uint32_t tx = span.x0; tx <= span.x1; ++tx) ++count[ty * tiles_x + tx];
      entry_count += size_t(span.y1 - span.y0 + 1) * (span.x1 - span.x0 + 1);
      continue;
    }
    ++stats.triangles_clipped;
    glm::dvec4 exact[3];
    for (int k = 0; k < 3; ++k)
      exact[k] = g.world_to_clip * glm::dvec4(glm::dvec3(g.world_position[idx[k]]), 1.0);
    Vec4 poly[kMaxClippedVertices];
    const int n = clipTriangle(planes, exact, poly);
    SetupResult last_result = SetupResult::Empty;
    bool drawn = false;
    for (int k = 1; k + 1 < n; ++k) {  // fan triangulation of the clipped polygon
      const Vec4 fan[3] = {poly[0], poly[k], poly[k + 1]};
      TriangleSetup s;
      last_result = setupTriangle(fan, grid.width, grid.height, cull, uint32_t(prim), s);
      if (last_result != SetupResult::Ok) continue;
      drawn = true;
      made.push_back(s);
      const TileSpan span = tileSpan(s, div);
      for (uint32_t ty = span.y0; ty <= span.y1; ++ty)
        for (uint32_t tx = span.x0; tx <= span.x1; ++tx) ++count[ty * tiles_x + tx];
      entry_count += size_t(span.y1 - span.y0 + 1) * (span.x1 - span.x0 + 1);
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
  stats.triangles_in += last - first;

  // Prefix sum: tile_offsets[t + 1] = the start of tile t (tile_offsets[1] = 0).
  uint32_t* const offsets = bins.tile_offsets.data();
  for (size_t t = 1; t <= tiles; ++t) offsets[t + 1] += offsets[t];

  // Pass 2: each setup's index into its tiles' lists, in draw order.
  bins.entries.resizeForOverwrite(entry_count);  // every entry is written below
  uint32_t* const entries = bins.entries.data();
  uint32_t* const cursor = offsets + 1;
  const uint32_t setup_count = uint32_t(made.size());
  const TriangleSetup* const setups = made.data();
  for (uint32_t i = 0; i < setup_count; ++i) {
    const TileSpan span = tileSpan(setups[i], div);
    for (uint32_t ty = span.y0; ty <= span.y1; ++ty)
      for (uint32_t tx = span.x0; tx <= span.x1; ++tx) entries[cursor[ty * tiles_x + tx]++] = i;
  }

  TriangleSetup* kept = store.claim(setup_count);
  if (kept) {
    bins.own_setups = LargeArray<TriangleSetup>();
  } else {
    bins.own_setups.resizeForOverwrite(setup_count);
    kept = bins.own_setups.data();
  }
  if (setup_count) std::memcpy(static_cast<void*>(kept), setups, setup_count * sizeof(TriangleSetup));
  bins.setups = kept;
  bins.setup_count = setup_count;
}

}  // namespace

void binTriangles(const FrameGeometry& geometry, const TileGrid& grid, BinnedFrame& frame,
                  PassClock* clock) {
  const size_t prims = geometry.primitiveCount();
  const size_t chunk_count = (prims + kTrianglesPerChunk - 1) / kTrianglesPerChunk;
  const ClipPlanes planes = ClipPlanes::forImage(grid.width, grid.height);
  TESSERA_CHECK_OP(grid.tile_size, <, 1 << 16);  // TileDivider's exactness
  const TileDivider div(grid.tile_size);
  {
    BusyScope serial(clock);
    frame.grid = grid;
    frame.stats = BinStats{};
    frame.chunks.resize(chunk_count);  // existing chunks keep their arrays
    frame.chunk_stats.assign(chunk_count, BinStats{});
    // Written for every vertex below (snapped where the code is 0): not cleared.
    frame.snapped.resizeForOverwrite(geometry.vertexCount());
    frame.vertex_codes.resizeForOverwrite(geometry.vertexCount());
    // One setup per triangle unless clipped into a fan: enough for nearly
    // every frame, and a scene that needed more once gets that from then on.
    frame.setup_store.reset(prims);
  }
  // Per vertex first: no dependencies from one vertex to the next, so the
  // divisions and roundings overlap, and each is done once, not per use.
  constexpr size_t kVertexGrain = 16384;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, geometry.vertexCount(), kVertexGrain),
                    [&](const tbb::blocked_range<size_t>& r) {
                      BusyScope busy(clock);
                      snapVertices(geometry, grid, planes, r.begin(), r.end(), frame);
                    });
  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    BusyScope busy(clock);
    const size_t first = c * kTrianglesPerChunk;
    const size_t last = std::min(prims, first + kTrianglesPerChunk);
    binChunk(geometry, grid, planes, div, frame, frame.setup_store, first, last,
             frame.chunks[c], frame.chunk_stats[c]);
  });
  BusyScope serial(clock);
  for (const BinStats& s : frame.chunk_stats) frame.stats.add(s);
  // Some chunks found no room (clipped fans): the next frame of this scene
  // gets room for all of them, allocated now so that it allocates nothing.
  const size_t made = frame.setup_store.claimed();
  if (made > frame.setup_store.capacity()) frame.setup_store.reserveForNext(made);
}

BinnedFrame binTriangles(const FrameGeometry& geometry, const TileGrid& grid, PassClock* clock) {
  BinnedFrame frame;
  binTriangles(geometry, grid, frame, clock);
  return frame;
}

}  // namespace tessera::raster
