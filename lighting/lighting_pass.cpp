#include "lighting/lighting_pass.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <vector>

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
  const SurfaceCoefficients c = gb.coefficients(p);
  sp.ka = c.ka;
  sp.kd = c.kd;
  sp.ks = c.ks;
  sp.ke = c.ke;
  sp.shininess = c.shininess;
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
// The planes' bands (8 of them, or 20 with per-pixel coefficients: up to
// 600 KB) stay in L2 until their tiles read them.
constexpr int kBandRows = 4;

// Neighbouring tiles of a row with the same light list (the 1-light frame:
// all the tiles the light reaches, and all the others) are shaded as one
// span of up to this many pixels' width: one gather, kernel call, compose
// and row write for up to 16 tiles instead of one each. Each pixel's sum
// depends only on its own inputs and the list, so the image is the same.
constexpr int kMaxSpanWidth = kMaxTilePixels / kBandRows;
static_assert(kMaxSpanWidth >= kMaxTileSide);

// Lines [first, last) of the image's planes (line l: pixels
// [l kLineFloats, (l + 1) kLineFloats)).
struct LineRun {
  size_t first, last;
};

// Per-thread scratch of the SIMD path: a span's inputs, sums and vectors.
struct TileScratch {
  TileShadingInput in;
  TileShadingOutput out;
  TileVector vectors[kMaxTilePixels];
  std::vector<LineRun> shown_lines;  // touchBand's
};

// The calling thread's scratch, kept for the thread's life: allocated per
// pass (zero-filled by make_unique), it cost page faults and a memset in
// every frame.
TileScratch& tileScratch() {
  thread_local std::unique_ptr<TileScratch> scratch(new TileScratch);
  return *scratch;
}

// The planes the shading step reads besides visibility (4-byte elements
// each): position, normal, and the per-pixel coefficients or the material
// plane.
constexpr int kMaxGatheredPlanes = 19;
struct GatheredPlanes {
  const void* plane[kMaxGatheredPlanes];
  int count = 0;
};
GatheredPlanes gatheredPlanes(const TilePlanes& t) {
  GatheredPlanes g;
  const auto add3 = [&](const float* const (&p)[3]) {
    for (const float* c : p) g.plane[g.count++] = c;
  };
  add3(t.position);
  add3(t.normal);
  if (t.shininess != nullptr) {
    for (const auto* p : {&t.ka, &t.kd, &t.ks, &t.ke}) add3(*p);
    g.plane[g.count++] = t.shininess;
  } else {
    g.plane[g.count++] = t.material;
  }
  return g;
}

struct TileRect {
  int x0, y0, x1, y1;
};
TileRect tileRect(const LightingTileGrid& grid, int tile) {
  const int x0 = (tile % grid.tiles_x) * grid.tile, y0 = (tile / grid.tiles_x) * grid.tile;
  return TileRect{x0, y0, std::min(grid.width, x0 + grid.tile),
                  std::min(grid.height, y0 + grid.tile)};
}

// Touches the lines of rows [y0, y1) of the planes the shading step reads,
// each plane's band front to back: all of visibility, and of the others
// only the lines that show a primitive, the only ones the shading reads
// (its loads are masked to the covered pixels). The resolve never writes
// the zeros of a background line on fresh memory, and a read here would
// fault its page in (on this kernel a read fault allocates a huge page
// like a write): pages of background stay untouched. Lines are the planes'
// own 64-byte lines (every plane starts on one, <tessera/gbuffer.h>), so a
// band that starts inside a line checks and touches it from its first
// pixel. `shown` is scratch: the runs of lines that show a primitive.
// Returns a value that depends on the loads.
uint32_t touchBand(const TilePlanes& tile_planes, const GatheredPlanes& planes, int width, int y0,
                   int y1, std::vector<LineRun>& shown) {
  const size_t p = size_t(y0) * size_t(width), end = size_t(y1) * size_t(width);
  const size_t line = size_t(kLineFloats);
  // Whether pixels [a, b) show a primitive: the AND of their ids is
  // kNoPrimitive (all bits) only if every one is empty.
  const auto shows = [&](size_t a, size_t b) {
    uint32_t all = kNoPrimitive;
    if (b - a == line) {
      for (size_t k = 0; k < line; ++k) all &= tile_planes.visibility[a + k];
    } else {
      for (size_t k = a; k < b; ++k) all &= tile_planes.visibility[k];
    }
    return all != kNoPrimitive;
  };
  shown.clear();
  for (size_t l = p / line; l * line < end; ++l) {
    if (!shows(std::max(l * line, p), std::min(l * line + line, end))) continue;
    if (!shown.empty() && shown.back().last == l) {
      ++shown.back().last;
    } else {
      shown.push_back(LineRun{l, l + 1});
    }
  }
  uint32_t sum = uint32_t(shown.size());
  for (int k = 0; k < planes.count; ++k) {
    const char* const plane = static_cast<const char*>(planes.plane[k]);
    for (const LineRun& run : shown) {
      for (size_t l = run.first; l < run.last; ++l) {
        uint32_t word;
        std::memcpy(&word, plane + std::max(l * line, p) * sizeof(float), sizeof(word));
        sum += word;
      }
    }
  }
  return sum;
}

// Whether tiles a and b have the same light list.
bool sameList(const TileLightLists& lists, int a, int b) {
  const size_t n = lists.count(a);
  if (lists.count(b) != n) return false;
  const uint32_t *la = lists.begin(a), *lb = lists.begin(b);
  return la == lb || n == 0 || std::memcmp(la, lb, n * sizeof(uint32_t)) == 0;
}

// What a span's shading needs besides the span: the same for every span.
struct SpanShading {
  TilePlanes planes;
  const LightSoA* soa;
  KernelOptions kernel;
  KernelIsa isa;
  float alpha_scale;
  const float* eye;  // null: orthographic, `view` everywhere
  float eye_at[3], view[3], ambient[3];
};

// Shades one span with the SIMD kernels and writes every pixel of it
// (background: transparent black, no lights). Returns the covered pixels.
uint64_t shadeSpan(const SpanShading& sh, const SpanRect& rect, const uint32_t* ids,
                   size_t count, TileScratch& s, const SpanImage& image) {
  int covered = 0;
  const int vectors = gatherSpan(sh.isa, sh.planes, rect, sh.alpha_scale, sh.eye, sh.view, s.in,
                                 s.vectors, &covered);
  if (covered > 0) shadeTileKernel(sh.isa, sh.kernel, s.in, *sh.soa, ids, count, s.out);
  composeSpan(sh.isa, sh.ambient, sh.planes, s.vectors, vectors, s.out, image);
  return uint64_t(covered);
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
  planes_ = tilePlanes(gb);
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
    const GatheredPlanes planes = gatheredPlanes(planes_);
    SpanShading sh;
    sh.planes = planes_;
    sh.soa = &soa;
    sh.kernel = KernelOptions{settings.specular, lights.ambient_mode == AmbientMode::OpenGL, toon,
                              settings.toon.bands, settings.toon.specular_threshold};
    sh.isa = options.isa;
    sh.alpha_scale = settings.specular == SpecularModel::BlinnPhong ? settings.blinn_scale : 1.0f;
    const Vec3 v = -camera.forward;
    sh.eye_at[0] = camera.eye.x, sh.eye_at[1] = camera.eye.y, sh.eye_at[2] = camera.eye.z;
    sh.view[0] = v.x, sh.view[1] = v.y, sh.view[2] = v.z;
    sh.eye = camera.camera.projection == ProjectionType::Orthographic ? nullptr : sh.eye_at;
    sh.ambient[0] = lights.ambient.x, sh.ambient[1] = lights.ambient.y;
    sh.ambient[2] = lights.ambient.z;
    const int span_tiles = std::max(1, kMaxSpanWidth / grid.tile);
    // The image written over the G-buffer's position.x and .y (the
    // Renderer's image_takes_gbuffer_planes): their background already
    // holds the image's zeros.
    const bool background_ba_zero =
        out.b.data() == planes_.position[0] && out.a.data() == planes_.position[1];
    // One task per row of tiles, walked band by band: a band's lines are
    // touched (loaded in memory order), then its part of every tile shaded.
    // (Touching the next band while shading this one measured the same;
    // software prefetches of it, spread over the spans, no better.)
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
        sum += touchBand(planes_, planes, gb.width, band, band_end, scratch.shown_lines);
        for (int tx = 0; tx < grid.tiles_x;) {
          const int tile = ty * grid.tiles_x + tx;
          int end = tx + 1;  // the span: tx and the next tiles with the same list
          while (end < grid.tiles_x && end - tx < span_tiles &&
                 sameList(lists, tile, ty * grid.tiles_x + end))
            ++end;
          const SpanRect rect{tx * grid.tile, band, std::min(gb.width, end * grid.tile),
                              band_end, size_t(gb.width)};
          const size_t count = lists.count(tile);
          const SpanImage image{out.r.data(),
                                out.g.data(),
                                out.b.data(),
                                out.a.data(),
                                light_count ? light_count->data() : nullptr,
                                float(count),
                                background_ba_zero};
          const uint64_t band_covered =
              shadeSpan(sh, rect, lists.begin(tile), count, scratch, image);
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
    // The reference reads the G-buffer's planes themselves: they must not
    // have moved to `out` since prepare().
    TESSERA_CHECK(gb.position.x.data() == planes_.position[0] &&
                  gb.position.y.data() == planes_.position[1]);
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
