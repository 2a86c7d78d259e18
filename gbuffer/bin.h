// Binning: the handoff between triangle setup and tile rasterization.
//
// Primitives are processed in fixed chunks of kTrianglesPerChunk (in
// parallel, one chunk per task); each chunk clips, sets up and bins its
// triangles into its own per-tile lists, stored compressed (one offsets
// array per chunk). A tile then walks the chunks in order, so every pixel
// sees its triangles in draw order whatever the thread count: no locks, and
// a deterministic frame.
//
// A BinnedFrame is the per-frame arena (llvmpipe's lp_scene): binning into
// one that a caller keeps (GBufferPass does) reuses its arrays, so a frame
// after the first allocates nothing and faults no fresh pages.
#pragma once

#include <cstdint>
#include <vector>

#include "core/large_array.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/setup.h"
#include "gbuffer/setup_store.h"

namespace tessera::raster {
struct PassClock;
}

namespace tessera::raster {

struct TileGrid {
  int width = 0, height = 0;  // image
  int tile_size = 64;
  int tiles_x = 0, tiles_y = 0;
  TileGrid() = default;
  TileGrid(int w, int h, int tile);
  int tileCount() const { return tiles_x * tiles_y; }
};

// One chunk's bins: 76 B per set-up triangle (in the frame's SetupStore, or
// the chunk's own_setups) plus 4 B per (triangle, tile).
struct ChunkBins {
  ChunkBins() = default;
  ChunkBins(const ChunkBins&) = delete;  // `setups` may point into own_setups
  ChunkBins& operator=(const ChunkBins&) = delete;
  ChunkBins(ChunkBins&&) noexcept = default;
  ChunkBins& operator=(ChunkBins&&) noexcept = default;

  const TriangleSetup* setups = nullptr;  // setup_count of them, in draw order
  uint32_t setup_count = 0;
  LargeArray<uint32_t> tile_offsets;  // tileCount() + 2 (the last is scratch): setups of
  LargeArray<uint32_t> entries;       //   tile t are entries[tile_offsets[t] .. tile_offsets[t+1])
  // The setups when the store had no room left (a frame whose clipped fans
  // outnumber its triangles, the first time); empty otherwise.
  LargeArray<TriangleSetup> own_setups;
};

// What binning counted, per primitive.
struct BinStats {
  uint64_t triangles_in = 0;
  uint64_t triangles_drawn = 0;      // at least one sample-sized piece set up
  uint64_t triangles_invalid = 0;    // NaN or infinite coordinates
  uint64_t triangles_culled = 0;     // back faces of single-sided materials
  uint64_t triangles_degenerate = 0; // zero area after snapping
  uint64_t triangles_outside = 0;    // clipped away or between samples
  uint64_t triangles_clipped = 0;    // needed the clipper
  void add(const BinStats& o);
};

struct BinnedFrame {
  TileGrid grid;
  std::vector<ChunkBins> chunks;  // in draw order; each keeps its arrays' capacity
  // Every chunk's setups: room for one per triangle, or for as many as a
  // frame of this scene made if more (gbuffer/setup_store.h).
  SetupStore setup_store;
  BinStats stats;
  // Scratch, per vertex of the frame (13 B): snapVertex's result where the
  // vertex is inside every clip plane, and its outcode (kNonFiniteVertex
  // for NaN or infinite coordinates).
  LargeArray<SnappedVertex> snapped;
  LargeArray<uint8_t> vertex_codes;
  std::vector<BinStats> chunk_stats;  // scratch, per chunk
  static constexpr uint8_t kNonFiniteVertex = 0x80;

  BinnedFrame() = default;
  BinnedFrame(const BinnedFrame&) = delete;  // tens of MB: never copied by accident
  BinnedFrame& operator=(const BinnedFrame&) = delete;
  BinnedFrame(BinnedFrame&&) = default;
  BinnedFrame& operator=(BinnedFrame&&) = default;
};

// Bins the frame into `frame`, reusing its storage (its previous contents are
// replaced). Runs in parallel inside the caller's task arena; adds its work
// to clock (gbuffer/pass_clock.h) when given one.
void binTriangles(const FrameGeometry& geometry, const TileGrid& grid, BinnedFrame& frame,
                  PassClock* clock = nullptr);
// The same into a fresh frame.
BinnedFrame binTriangles(const FrameGeometry& geometry, const TileGrid& grid,
                         PassClock* clock = nullptr);

}  // namespace tessera::raster
