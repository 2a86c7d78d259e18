// The G-buffer pass: bin (clip, set up, bin) then, per tile in parallel,
// rasterize and resolve. Runs inside the caller's oneTBB task arena, which
// sets the thread count.
#pragma once

#include <atomic>
#include <cstdint>

#include <tessera/image.h>

#include <tessera/frame_camera.h>
#include "gbuffer/bin.h"
#include "gbuffer/frame_geometry.h"
#include <tessera/gbuffer.h>
#include "gbuffer/raster_kernel.h"

namespace tessera {

struct RasterSettings {
  int tile_size = 64;
  // Tiles that do not meet this rectangle are cleared to the empty values
  // instead of rasterized (a region render); empty: every tile.
  PixelRect only{};
  // Set (from any thread): the remaining tiles are skipped, leaving the
  // G-buffer unspecified; the caller reports the cancellation.
  const std::atomic<bool>* cancel = nullptr;
  bool gouraud = false;  // resolve the vertex-lit colours (FrameGeometry::vertex_colour_*)
  // Fill the G-buffer's per-pixel coefficient planes even where every
  // material's pixels share its coefficients (no textures, no vertex
  // colours) and the material table would do. They are filled anyway where
  // coefficients vary per pixel (coefficientsVaryPerPixel).
  bool per_pixel_coefficients = false;
  // The tile walk: the widest SIMD kernel by default; every choice writes the
  // same bits. Avx512 also resolves with the SIMD resolve kernel (the others
  // with the scalar resolve), again bit for bit.
  raster::RasterIsa isa = raster::bestRasterIsa();
  // Fill GBufferPassStats' *_cpu_ms (thread CPU time, a system call per
  // scope: gbuffer/pass_clock.h); off, they stay 0.
  bool thread_cpu_times = false;
};

// Whether some pixel of the frame may have coefficients other than its
// material's: a textured material (any texture) or vertex colours.
bool coefficientsVaryPerPixel(const FrameGeometry& geometry);

struct GBufferPassStats {
  raster::BinStats bins;
  uint64_t fragments = 0;  // samples inside a triangle, before the depth test
  double allocate_ms = 0.0;
  double bin_ms = 0.0;
  // The *_cpu_ms only with RasterSettings::thread_cpu_times, else 0.
  double bin_cpu_ms = 0.0;  // thread CPU time of binning (clip, set up, bin)
  double raster_ms = 0.0;  // rasterize + resolve
  double total_ms = 0.0;   // the whole pass, wall time
  double busy_ms = 0.0;    // summed over threads (gbuffer/pass_clock.h)
  double cpu_ms = 0.0;     // thread CPU time of the same work
  double walk_cpu_ms = 0.0;     // of which the tile walks (clear + raster)
  double resolve_cpu_ms = 0.0;  // and the attribute resolve

  // Upper bound on the fraction of total_ms during which only one thread
  // worked, for a pass run on `threads` threads.
  double singleThreadFraction(int threads) const;
};

// The pass as an object that keeps its per-frame bin arena (the bins of
// the last frame, a few tens of MB at 250k triangles): rendering frame
// after frame with one GBufferPass and one GBuffer allocates and faults
// nothing after the first frame.
class GBufferPass {
 public:
  GBufferPass() = default;
  GBufferPass(const GBufferPass&) = delete;
  GBufferPass& operator=(const GBufferPass&) = delete;

  GBufferPassStats render(const FrameGeometry& geometry, const FrameCamera& camera,
                          const RasterSettings& settings, GBuffer& gbuffer);

 private:
  raster::BinnedFrame bins_;
};

// One frame with a fresh arena: GBufferPass().render(...).
GBufferPassStats renderGBuffer(const FrameGeometry& geometry, const FrameCamera& camera,
                               const RasterSettings& settings, GBuffer& gbuffer);

}  // namespace tessera
