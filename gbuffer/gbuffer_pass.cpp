#include "gbuffer/gbuffer_pass.h"

#include <algorithm>
#include <atomic>

#include <tbb/parallel_for.h>

#include "core/stopwatch.h"
#include "gbuffer/pass_clock.h"
#include "gbuffer/raster_tile.h"
#include "gbuffer/resolve.h"
#include "gbuffer/surface_coefficients.h"

namespace tessera {

double GBufferPassStats::singleThreadFraction(int threads) const {
  if (threads < 2 || total_ms <= 0.0) return 1.0;
  const double one = (double(threads) * total_ms - busy_ms) / double(threads - 1);
  return std::clamp(one / total_ms, 0.0, 1.0);
}

bool coefficientsVaryPerPixel(const FrameGeometry& geometry) {
  if (!geometry.color.empty()) return true;
  for (const MaterialTextures& t : geometry.material_textures)
    if (t.textured) return true;
  return false;
}

GBufferPassStats renderGBuffer(const FrameGeometry& geometry, const FrameCamera& camera,
                               const RasterSettings& settings, GBuffer& gbuffer) {
  GBufferPass pass;
  return pass.render(geometry, camera, settings, gbuffer);
}

GBufferPassStats GBufferPass::render(const FrameGeometry& geometry, const FrameCamera& camera,
                                     const RasterSettings& settings, GBuffer& gbuffer) {
  GBufferPassStats stats;
  raster::PassClock clock(settings.thread_cpu_times);
  const Stopwatch start;
  // Neither a fresh buffer nor a reused one is filled: each tile task clears
  // and writes its own pixels (faulting fresh pages in as it goes), and on
  // fresh memory leaves the zeros of empty pixels as they are.
  const bool per_pixel = settings.per_pixel_coefficients || coefficientsVaryPerPixel(geometry);
  const bool planes_zero =
      gbuffer.reshape(camera.width, camera.height, settings.gouraud, per_pixel);
  gbuffer.material_coefficients.resize(geometry.materials.size());
  for (size_t m = 0; m < geometry.materials.size(); ++m)
    gbuffer.material_coefficients[m] = materialCoefficients(geometry.materials[m]);
  stats.allocate_ms = start.ms();

  Stopwatch t0;
  const raster::TileGrid grid(camera.width, camera.height, settings.tile_size);
  const int64_t cpu_before_bin = clock.cpu_ns.load();
  raster::binTriangles(geometry, grid, bins_, &clock);
  const raster::BinnedFrame& frame = bins_;
  stats.bins = frame.stats;
  stats.bin_ms = t0.ms();
  stats.bin_cpu_ms = double(clock.cpu_ns.load() - cpu_before_bin) * 1e-6;

  t0.restart();
  std::atomic<uint64_t> fragments{0};
  raster::PassClock walk_clock(settings.thread_cpu_times);
  raster::PassClock resolve_clock(settings.thread_cpu_times);
  // One task per tile (grain 1): tiles are uneven, so let oneTBB balance them.
  tbb::parallel_for(0, grid.tileCount(), [&](int tile) {
    if (settings.cancel && settings.cancel->load(std::memory_order_relaxed)) return;
    raster::BusyScope busy(&clock);
    const raster::TileRect rect = raster::tileRect(grid, tile);
    if (!settings.only.empty() &&
        !settings.only.intersects(PixelRect{rect.x0, rect.y0, rect.x1, rect.y1})) {
      raster::clearTile(rect, gbuffer);  // then the resolve writes the empty values
      raster::resolveTile(geometry, camera, rect, gbuffer,
                          settings.isa == raster::RasterIsa::Avx512, planes_zero);
      return;
    }
    {
      raster::BusyScope walk(&walk_clock);
      fragments.fetch_add(
          raster::rasterTile(frame, tile, gbuffer, settings.isa, &geometry, &camera),
          std::memory_order_relaxed);
    }
    raster::BusyScope resolve(&resolve_clock);
    raster::resolveTile(geometry, camera, raster::tileRect(grid, tile), gbuffer,
                        settings.isa == raster::RasterIsa::Avx512, planes_zero);
  });
  stats.raster_ms = t0.ms();
  stats.fragments = fragments.load();
  stats.total_ms = start.ms();
  stats.busy_ms = double(clock.busy_ns.load()) * 1e-6;
  stats.cpu_ms = double(clock.cpu_ns.load()) * 1e-6;
  stats.walk_cpu_ms = double(walk_clock.cpu_ns.load()) * 1e-6;
  stats.resolve_cpu_ms = double(resolve_clock.cpu_ns.load()) * 1e-6;
  return stats;
}

}  // namespace tessera
