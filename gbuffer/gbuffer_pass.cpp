#include "gbuffer/gbuffer_pass.h"

#include <chrono>

#include <tbb/parallel_for.h>

#include "gbuffer/raster_tile.h"
#include "gbuffer/resolve.h"

namespace tessera {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

GBufferPassStats renderGBuffer(const FrameGeometry& geometry, const FrameCamera& camera,
                               const RasterSettings& settings, GBuffer& gbuffer) {
  GBufferPassStats stats;
  gbuffer.allocate(camera.width, camera.height, settings.gouraud);

  auto t0 = std::chrono::steady_clock::now();
  const raster::TileGrid grid(camera.width, camera.height, settings.tile_size);
  const raster::BinnedFrame frame = raster::binTriangles(geometry, grid);
  stats.bins = frame.stats;
  stats.bin_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  // One task per tile (grain 1): tiles are uneven, so let oneTBB balance them.
  tbb::parallel_for(0, grid.tileCount(), [&](int tile) {
    raster::rasterTile(frame, tile, gbuffer);
    raster::resolveTile(geometry, camera, raster::tileRect(grid, tile), gbuffer);
  });
  stats.raster_ms = msSince(t0);
  return stats;
}

}  // namespace tessera
