#include "lighting/lighting_pass.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "lighting/light_soa.h"
#include "lighting/shade_point.h"
#include "lighting/tile_bounds.h"

namespace tessera {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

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

// Per-thread scratch of the SIMD path: a tile's inputs and outputs.
struct TileScratch {
  TileShadingInput in;
  TileShadingOutput out;
  size_t pixel[kMaxTilePixels];  // image index of scratch slot i (covered pixels only)
};

void shadeTileSimd(const GBuffer& gb, const FrameCamera& camera, const LightSet& lights,
                   const LightSoA& soa, const ShadingSettings& settings,
                   const LightingOptions& options, int x0, int y0, int x1, int y1,
                   const uint32_t* ids, size_t count, TileScratch& s, RgbaImage& out) {
  // Gather the covered pixels, padded to a whole number of widest vectors.
  const float alpha_scale =
      settings.specular == SpecularModel::BlinnPhong ? settings.blinn_scale : 1.0f;
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t p = gb.index(x, y);
      if (!isCovered(gb.visibility[p])) continue;
      const Vec3 pos = gb.position.get(p), v = camera.viewDirection(pos);
      s.in.px[n] = pos.x;
      s.in.py[n] = pos.y;
      s.in.pz[n] = pos.z;
      s.in.nx[n] = gb.normal.x[p];
      s.in.ny[n] = gb.normal.y[p];
      s.in.nz[n] = gb.normal.z[p];
      s.in.vx[n] = v.x;
      s.in.vy[n] = v.y;
      s.in.vz[n] = v.z;
      s.in.alpha[n] = alpha_scale * gb.shininess[p];
      s.pixel[n++] = p;
    }
  }
  if (n == 0) return;
  const int padded = (n + kTileBlock - 1) / kTileBlock * kTileBlock;
  for (int i = n; i < padded; ++i) {  // inert lanes: finite values, results unused
    s.in.px[i] = s.in.py[i] = s.in.pz[i] = 0.0f;
    s.in.nx[i] = s.in.ny[i] = 0.0f;
    s.in.nz[i] = 1.0f;
    s.in.vx[i] = s.in.vy[i] = 0.0f;
    s.in.vz[i] = 1.0f;
    s.in.alpha[i] = 1.0f;
  }
  s.in.count = padded;
  const KernelOptions ko{settings.specular, lights.ambient_mode == AmbientMode::OpenGL};
  shadeTileKernel(options.isa, ko, s.in, soa, ids, count, s.out);

  for (int i = 0; i < n; ++i) {
    const size_t p = s.pixel[i];
    const Vec3 ka = gb.ka.get(p), kd = gb.kd.get(p), ks = gb.ks.get(p);
    const Vec3 ambient = lights.ambient + Vec3(s.out.a_r[i], s.out.a_g[i], s.out.a_b[i]);
    const Vec3 c = gb.ke.get(p) + ka * ambient + kd * Vec3(s.out.d_r[i], s.out.d_g[i], s.out.d_b[i]) +
                   ks * Vec3(s.out.s_r[i], s.out.s_g[i], s.out.s_b[i]);
    writePixel(out, p, c);
  }
}

}  // namespace

LightingStats shadeGBuffer(const GBuffer& gb, const FrameCamera& camera, const LightSet& lights,
                           const ShadingSettings& settings, const LightingOptions& options,
                           RgbaImage& out, Plane<float>* light_count) {
  LightingStats stats;
  // Every pixel is written below (background included): no clearing pass.
  out.resizeUninitialized(gb.width, gb.height);
  if (light_count) light_count->resizeUninitialized(gb.pixelCount());
  const LightingTileGrid grid(gb.width, gb.height, std::clamp(options.tile_size, 4, 32));

  auto t0 = Clock::now();
  const std::vector<TileDepthBounds> bounds = computeTileDepthBounds(gb, grid);
  stats.bounds_ms = msSince(t0);

  t0 = Clock::now();
  const TileLightLists lists = buildTileLightLists(lights, camera, grid, bounds, options.culling);
  stats.cull_ms = msSince(t0);

  t0 = Clock::now();
  const LightSoA soa = makeLightSoA(lights);
  tbb::enumerable_thread_specific<std::unique_ptr<TileScratch>> scratch(
      [] { return std::make_unique<TileScratch>(); });
  std::atomic<uint64_t> evaluations{0}, covered{0};
  tbb::parallel_for(0, grid.count(), [&](int tile) {
    const int x0 = (tile % grid.tiles_x) * grid.tile, y0 = (tile / grid.tiles_x) * grid.tile;
    const int x1 = std::min(gb.width, x0 + grid.tile), y1 = std::min(gb.height, y0 + grid.tile);
    const uint32_t* ids = lists.begin(tile);
    const size_t count = lists.count(tile);
    uint64_t tile_covered = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const size_t p = gb.index(x, y);
        if (!isCovered(gb.visibility[p])) {  // background: transparent black, no lights
          out.r[p] = out.g[p] = out.b[p] = out.a[p] = 0.0f;
          if (light_count) (*light_count)[p] = 0.0f;
          continue;
        }
        ++tile_covered;
        if (light_count) (*light_count)[p] = float(count);
        if (options.toon) {
          writePixel(out, p, shadePointToon(surfaceAt(gb, camera, p), lights, ids, count, settings));
        } else if (options.path == LightingPath::Reference) {
          writePixel(out, p, shadePoint(surfaceAt(gb, camera, p), lights, ids, count, settings));
        }
      }
    }
    if (!options.toon && options.path == LightingPath::Simd && tile_covered > 0) {
      shadeTileSimd(gb, camera, lights, soa, settings, options, x0, y0, x1, y1, ids, count,
                    *scratch.local(), out);
    }
    covered += tile_covered;
    evaluations += tile_covered * count;
  });
  stats.shade_ms = msSince(t0);
  stats.light_pixel_evaluations = evaluations.load();
  stats.covered_pixels = covered.load();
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
