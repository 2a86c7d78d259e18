// The G-buffer pass: bin (clip, set up, bin) then, per tile in parallel,
// rasterize and resolve. Runs inside the caller's oneTBB task arena, which
// sets the thread count.
#pragma once

#include "core/frame_camera.h"
#include "gbuffer/bin.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer.h"

namespace tessera {

struct RasterSettings {
  int tile_size = 64;
  bool gouraud = false;  // resolve the vertex-lit colours (FrameGeometry::vertex_colour_*)
};

struct GBufferPassStats {
  raster::BinStats bins;
  double bin_ms = 0.0;
  double raster_ms = 0.0;  // rasterize + resolve
};

GBufferPassStats renderGBuffer(const FrameGeometry& geometry, const FrameCamera& camera,
                               const RasterSettings& settings, GBuffer& gbuffer);

}  // namespace tessera
