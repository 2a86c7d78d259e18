#include "lighting/lighting_pass.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/check.h"
#include "core/denormals.h"
#include "core/stopwatch.h"
#include "lighting/light_soa.h"
#include "lighting/shade_point.h"
#include "lighting/tile_bounds.h"
#include "lighting/tile_rows.h"

namespace tessera {
namespace {

SurfacePoint surfaceAt(const GBuffer& gb, const FrameCamera& camera, size_t p) {
  SurfacePoint sp;
  sp.position = gb.position.get(p);
  sp.normal = gb.normal.get(p);
  sp.view = camera.viewDirection(sp.position);
  sp.ka = gb.ka.get(p);
  sp.kd = gb.kd.get(p);
  sp.ks = gb.ks.get(p);
  sp.ke = gb.ke.get(p);
  sp.shininess = gb.shininess[p];
  return sp;
}

void writePixel(RgbaImage& out, size_t p, const Vec3& c) {
  out.r[p] = c.x;
  out.g[p] = c.y;
  out.b[p] = c.z;
  out.a[p] = 1.0f;
}

// The shading step walks the image in bands of this many rows: each
// plane's band (30 KB at 1080p) is touched front to back, then the band's
// part of every tile in the row of tiles is shaded with the tile's list.
// Twenty planes' bands, 600 KB, stay in L2 until their tiles read them.
constexpr int kBandRows = 4;

// Neighbouring tiles of a row with the same light list (the 1-light frame:
// all the tiles the light reaches, and all the others) are shaded as one
// span of up to this many pixels' width: one gather, kernel call, compose
// and row write for up to 16 tiles instead of one each. Each pixel's sum
// depends only on its own inputs and the list, so the image is the same.
constexpr int kMaxSpanWidth = kMaxTilePixels / kBandRows;
static_assert(kMaxSpanWidth >= kMaxTileSide);

// Per-thread scratch of the SIMD path: a span's inputs and outputs.
struct TileScratch {
  TileShadingInput in;
  TileShadingOutput out;
  TileColour colour;
  // The tile's covered pixels as runs along its rows. Covered pixels mostly
  // come in whole tile rows, so the gather and the write-back move whole
  // vectors and rows, not single pixels.
  TileRun runs[kMaxTilePixels];
  // One image row of the span as it is written: R, G, B, A, light count.
  alignas(64) float row[5][kMaxSpanWidth];
};

// The calling thread's scratch, kept for the thread's life: allocated per
// pass (160 KB a thread, zero-filled by make_unique), it cost page faults
// and a memset in every frame.
TileScratch& tileScratch() {
  thread_local std::unique_ptr<TileScratch> scratch(new TileScratch);
  return *scratch;
}

// A run is most often a whole row of a 16-pixel tile: that copy is inlined
// as a fixed 64-byte move instead of a library memcpy call per plane and
// row (288 calls a tile; the 1-light pass went from 12.7 to 12.1 ms).
inline void copyFloats(float* dst, const float* src, int length) {
  if (length == 16) {
    std::memcpy(dst, src, 16 * sizeof(float));
  } else {
    std::memcpy(dst, src, size_t(length) * sizeof(float));
  }
}

// The float planes the shading step reads (visibility aside).
constexpr int kGatheredPlanes = 19;
void gatheredPlanes(const GBuffer& gb, const float* (&planes)[kGatheredPlanes]) {
  int k = 0;
  for (const Plane3* p : {&gb.position, &gb.normal, &gb.ka, &gb.kd, &gb.ks, &gb.ke}) {
    planes[k++] = p->x.data();
    planes[k++] = p->y.data();
    planes[k++] = p->z.data();
  }
  planes[k] = gb.shininess.data();
}

TilePlanes tilePlanes(const GBuffer& gb) {
  const auto xyz = [](const Plane3& p, const float* (&dst)[3]) {
    dst[0] = p.x.data();
    dst[1] = p.y.data();
    dst[2] = p.z.data();
  };
  TilePlanes t;
  xyz(gb.position, t.position);
  xyz(gb.normal, t.normal);
  t.shininess = gb.shininess.data();
  xyz(gb.ka, t.ka);
  xyz(gb.kd, t.kd);
  xyz(gb.ks, t.ks);
  xyz(gb.ke, t.ke);
  return t;
}

struct TileRect {
  int x0, y0, x1, y1;
};
TileRect tileRect(const LightingTileGrid& grid, int tile) {
  const int x0 = (tile % grid.tiles_x) * grid.tile, y0 = (tile / grid.tiles_x) * grid.tile;
  return TileRect{x0, y0, std::min(grid.width, x0 + grid.tile),
                  std::min(grid.height, y0 + grid.tile)};
}

// Touches every line of rows [y0, y1) of the planes the shading step reads,
// each plane's band front to back. Returns a value that depends on them.
uint32_t touchBand(const GBuffer& gb, const float* const (&planes)[kGatheredPlanes], int y0,
                   int y1) {
  const size_t p = gb.index(0, y0), bytes = size_t(y1 - y0) * size_t(gb.width) * sizeof(float);
  uint32_t sum = touchLines(gb.visibility.data() + p, bytes);
  for (const float* plane : planes) sum += touchLines(plane + p, bytes);
  return sum;
}

// Whether tiles a and b have the same light list.
bool sameList(const TileLightLists& lists, int a, int b) {
  const size_t n = lists.count(a);
  if (lists.count(b) != n) return false;
  const uint32_t *la = lists.begin(a), *lb = lists.begin(b);
  return la == lb || n == 0 || std::memcmp(la, lb, n * sizeof(uint32_t)) == 0;
}

// Writes the tile's image rows (and light-count rows): the covered pixels'
// colours, A = 1 and the list length; transparent black and 0 elsewhere.
void writeTile(const GBuffer& gb, const TileRect& t, TileScratch& s, int run_count, size_t count,
               RgbaImage& out, Plane<float>* light_count) {
  const int w = t.x1 - t.x0;
  float* const planes[5] = {out.r.data(), out.g.data(), out.b.data(), out.a.data(),
                            light_count ? light_count->data() : nullptr};
  const int channels = light_count ? 5 : 4;
  const float* const colour[3] = {s.colour.r, s.colour.g, s.colour.b};
  float (&row)[5][kMaxSpanWidth] = s.row;
  int r = 0;
  for (int y = t.y0; y < t.y1; ++y) {
    const size_t p = gb.index(t.x0, y);
    if (r < run_count && s.runs[r].image == p && s.runs[r].length == w) {
      // A fully covered row (the common case): its colours are in place.
      const int slot = s.runs[r++].slot;
      for (int c = 0; c < 3; ++c) storeRowStreaming(planes[c] + p, colour[c] + slot, w);
      std::fill_n(row[3], w, 1.0f);
      storeRowStreaming(planes[3] + p, row[3], w);
      if (light_count) {
        std::fill_n(row[4], w, float(count));
        storeRowStreaming(planes[4] + p, row[4], w);
      }
      continue;
    }
    for (int c = 0; c < channels; ++c) std::fill_n(row[c], w, 0.0f);
    for (; r < run_count && s.runs[r].image < p + size_t(w); ++r) {
      const TileRun& run = s.runs[r];
      const int x = int(run.image - p);
      for (int c = 0; c < 3; ++c) copyFloats(row[c] + x, colour[c] + run.slot, run.length);
      std::fill_n(row[3] + x, run.length, 1.0f);
      std::fill_n(row[4] + x, run.length, float(count));
    }
    for (int c = 0; c < channels; ++c) storeRowStreaming(planes[c] + p, row[c], w);
  }
}

// Shades one tile with the SIMD kernels and writes every pixel of it
// (background: transparent black, no lights). Returns the covered pixels.
uint64_t shadeTileSimd(const GBuffer& gb, const TilePlanes& planes, const FrameCamera& camera,
                       const LightSet& lights, const LightSoA& soa,
                       const ShadingSettings& settings, bool toon,
                       const LightingOptions& options, const TileRect& t, const uint32_t* ids,
                       size_t count, TileScratch& s, RgbaImage& out,
                       Plane<float>* light_count) {
  int n = 0, run_count = 0;
  for (int y = t.y0; y < t.y1; ++y) {
    const size_t row = gb.index(0, y);
    const uint32_t* const vis = gb.visibility.data() + row;
    for (int x = t.x0; x < t.x1;) {
      if (!isCovered(vis[x])) {
        ++x;
        continue;
      }
      int end = x + 1;
      while (end < t.x1 && isCovered(vis[end])) ++end;
      s.runs[run_count++] = TileRun{row + size_t(x), n, end - x};
      n += end - x;
      x = end;
    }
  }
  if (n == 0) {
    writeTile(gb, t, s, 0, count, out, light_count);
    return 0;
  }

  // Gather the covered pixels' inputs, padded to a whole number of widest
  // vectors, straight from the planes (vector moves in the kernel's ISA).
  const float alpha_scale =
      settings.specular == SpecularModel::BlinnPhong ? settings.blinn_scale : 1.0f;
  TileShadingInput& in = s.in;
  const bool ortho = camera.camera.projection == ProjectionType::Orthographic;
  const Vec3 v = -camera.forward;
  const float eye[3] = {camera.eye.x, camera.eye.y, camera.eye.z}, view[3] = {v.x, v.y, v.z};
  gatherTileInputs(options.isa, planes, s.runs, run_count, n, alpha_scale,
                   ortho ? nullptr : eye, view, in);
  const KernelOptions ko{settings.specular, lights.ambient_mode == AmbientMode::OpenGL, toon,
                         settings.toon.bands, settings.toon.specular_threshold};
  shadeTileKernel(options.isa, ko, in, soa, ids, count, s.out);
  const float ambient[3] = {lights.ambient.x, lights.ambient.y, lights.ambient.z};
  composeTileRuns(options.isa, ambient, planes, s.runs, run_count, s.out, s.colour);
  writeTile(gb, t, s, run_count, count, out, light_count);
  return uint64_t(n);
}

}  // namespace

LightingStats LightingPass::prepare(const GBuffer& gb, const FrameCamera& camera,
                                   const LightSet& lights, const LightingOptions& options) {
  gbuffer_ = &gb;
  camera_ = &camera;
  lights_ = &lights;
  options_ = options;
  grid_ = LightingTileGrid(gb.width, gb.height, std::clamp(options.tile_size, 4, 32));
  LightingStats stats;
  Stopwatch t0;
  // Without culling no list reads the bounds; only clusters read slice masks.
  if (options.culling == CullingMode::None) {
    bounds_.clear();
  } else {
    computeTileDepthBounds(gb, grid_, options.isa, options.culling == CullingMode::Clusters,
                           bounds_);
  }
  stats.bounds_ms = t0.ms();

  t0.restart();
  buildTileLightLists(lights, camera, grid_, bounds_, options.culling, options.isa, lists_);
  stats.cull_ms = t0.ms();
  soa_ = makeLightSoA(lights);
  return stats;
}

LightingStats LightingPass::shade(const ShadingSettings& settings, bool toon, RgbaImage& out,
                                  Plane<float>* light_count,
                                  const std::atomic<bool>* cancel) const {
  TESSERA_CHECK(gbuffer_ != nullptr);
  const GBuffer& gb = *gbuffer_;
  const FrameCamera& camera = *camera_;
  const LightSet& lights = *lights_;
  const LightingOptions& options = options_;
  const LightingTileGrid& grid = grid_;
  const TileLightLists& lists = lists_;
  const LightSoA& soa = soa_;
  LightingStats stats;
  // Every pixel is written below (background included): no clearing pass.
  out.resizeUninitialized(gb.width, gb.height);
  if (light_count) light_count->resizeUninitialized(gb.pixelCount());

  Stopwatch t0;
  std::atomic<uint64_t> evaluations{0}, covered{0};
  if (options.path == LightingPath::Simd) {
    const float* planes[kGatheredPlanes];
    gatheredPlanes(gb, planes);
    const TilePlanes tile_planes = tilePlanes(gb);
    const int span_tiles = std::max(1, kMaxSpanWidth / grid.tile);
    // One task per row of tiles, walked band by band: a band's lines are
    // touched (loaded in memory order), then its part of every tile shaded.
    // (Touching the next band while shading this one measured the same.)
    std::atomic<uint32_t> touched{0};
    tbb::parallel_for(0, grid.tiles_y, [&](int ty) {
      const ScopedFlushDenormals no_denormals;  // core/denormals.h: 2x in the kernel
      TileScratch& scratch = tileScratch();
      uint64_t row_covered = 0, row_evaluations = 0;
      uint32_t sum = 0;
      const int y0 = ty * grid.tile, y1 = std::min(gb.height, y0 + grid.tile);
      for (int band = y0; band < y1; band += kBandRows) {
        if (cancel && cancel->load(std::memory_order_relaxed)) break;
        const int band_end = std::min(y1, band + kBandRows);
        sum += touchBand(gb, planes, band, band_end);
        for (int tx = 0; tx < grid.tiles_x;) {
          const int tile = ty * grid.tiles_x + tx;
          int end = tx + 1;  // the span: tx and the next tiles with the same list
          while (end < grid.tiles_x && end - tx < span_tiles &&
                 sameList(lists, tile, ty * grid.tiles_x + end))
            ++end;
          const TileRect t{tx * grid.tile, band, std::min(gb.width, end * grid.tile), band_end};
          const size_t count = lists.count(tile);
          const uint64_t band_covered =
              shadeTileSimd(gb, tile_planes, camera, lights, soa, settings, toon, options, t,
                            lists.begin(tile), count, scratch, out, light_count);
          row_covered += band_covered;
          row_evaluations += band_covered * count;
          tx = end;
        }
      }
      streamFence();  // the image's streaming stores, before the task ends
      touched.fetch_add(sum, std::memory_order_relaxed);  // keeps the touching loads
      covered += row_covered;
      evaluations += row_evaluations;
    });
  } else {
    tbb::parallel_for(0, grid.count(), [&](int tile) {
      if (cancel && cancel->load(std::memory_order_relaxed)) return;
      const TileRect t = tileRect(grid, tile);
      const uint32_t* ids = lists.begin(tile);
      const size_t count = lists.count(tile);
      uint64_t tile_covered = 0;  // the exact scalar paths, pixel by pixel
      for (int y = t.y0; y < t.y1; ++y) {
        for (int x = t.x0; x < t.x1; ++x) {
          const size_t p = gb.index(x, y);
          if (!isCovered(gb.visibility[p])) {  // background: transparent black, no lights
            out.r[p] = out.g[p] = out.b[p] = out.a[p] = 0.0f;
            if (light_count) (*light_count)[p] = 0.0f;
            continue;
          }
          ++tile_covered;
          if (light_count) (*light_count)[p] = float(count);
          if (toon) {
            writePixel(out, p,
                       shadePointToon(surfaceAt(gb, camera, p), lights, ids, count, settings));
          } else {
            writePixel(out, p,
                       shadePoint(surfaceAt(gb, camera, p), lights, ids, count, settings));
          }
        }
      }
      covered += tile_covered;
      evaluations += tile_covered * count;
    });
  }
  stats.shade_ms = t0.ms();
  stats.light_pixel_evaluations = evaluations.load();
  stats.covered_pixels = covered.load();
  return stats;
}

LightingStats shadeGBuffer(const GBuffer& gb, const FrameCamera& camera, const LightSet& lights,
                           const ShadingSettings& settings, const LightingOptions& options,
                           RgbaImage& out, Plane<float>* light_count) {
  LightingPass pass;
  const LightingStats prepared = pass.prepare(gb, camera, lights, options);
  LightingStats stats = pass.shade(settings, false, out, light_count);
  stats.bounds_ms = prepared.bounds_ms;
  stats.cull_ms = prepared.cull_ms;
  return stats;
}

void copyGouraud(const GBuffer& gb, RgbaImage& out) {
  out.reset(gb.width, gb.height);
  tbb::parallel_for(size_t(0), gb.pixelCount(), [&](size_t p) {
    if (!isCovered(gb.visibility[p])) return;
    writePixel(out, p, gb.gouraud.get(p));
  });
}

}  // namespace tessera
