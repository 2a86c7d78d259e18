// The lighting pass: SHADING.md's sum at every covered pixel, tile by tile
// in parallel, in Lauritzen's three steps:
//   computeTileDepthBounds (lighting/tile_bounds.h)
//   buildTileLightLists    (lighting/cull.h)
//   shade each tile         the SIMD kernel (lighting/shade_tile.h), or the
//                           exact scalar reference (lighting/shade_point.h)
// Steps 1 and 2 run once per frame (LightingPass::prepare) and every lit
// variant (Phong, toon) is shaded from the same lists; toon's outlines are
// a post pass (lighting/toon_outline.h).
#pragma once

#include <atomic>

#include <tessera/frame_camera.h>
#include <tessera/image.h>
#include <tessera/gbuffer.h>
#include "lighting/cull.h"
#include "lighting/light_soa.h"
#include "lighting/light_terms.h"
#include "lighting/shade_tile.h"
#include <tessera/shading.h>

namespace tessera {

enum class LightingPath {
  Simd,       // the kernel for `isa`
  Reference,  // shadePoint per pixel, exact pow: what tests compare against
};

struct LightingOptions {
  CullingMode culling = CullingMode::Tiles;
  int tile_size = 16;  // 4..32 pixels
  LightingPath path = LightingPath::Simd;
  KernelIsa isa = bestKernelIsa();
};

struct LightingStats {
  double bounds_ms = 0, cull_ms = 0, shade_ms = 0;
  uint64_t light_pixel_evaluations = 0;  // sum over covered pixels of their list length
  uint64_t covered_pixels = 0;
  double averageLightsPerPixel() const {
    return covered_pixels ? double(light_pixel_evaluations) / double(covered_pixels) : 0.0;
  }
};

// The pass as an object that keeps its per-frame arrays (tile bounds, light
// lists, the lights in SIMD layout) from frame to frame. prepare() runs
// steps 1 and 2 once per frame; shade() runs step 3 for each lit variant
// over the same lists. The G-buffer, camera and lights given to prepare()
// must stay alive and unchanged until the last shade(), with one
// exception: prepare() records where the planes the shading reads are, and
// the SIMD path reads that memory even after a plane has moved to `out`.
// So the image may be written over the G-buffer's own planes (the
// Renderer's RenderSettings::image_takes_gbuffer_planes): depth and
// view_depth, which only prepare() reads, and position.x and .y, which
// the shading reads at each pixel before it writes that pixel (one lit
// variant only: the next would read the image as positions). An image
// whose B and A are those position planes keeps the planes' empty value,
// 0, as its background B and A: those zeros are not stored.
class LightingPass {
 public:
  // Tile depth bounds and light lists; fills bounds_ms and cull_ms.
  LightingStats prepare(const GBuffer& gbuffer, const FrameCamera& camera, const LightSet& lights,
                        const LightingOptions& options);
  // Writes the lit image (A = 1 on covered pixels) and, when light_count is
  // given, the number of lights evaluated at each pixel (0 on background).
  // toon: SHADING.md's quantized diffuse and specular factors.
  // A set `cancel` skips the remaining tiles (the image is then unspecified).
  LightingStats shade(const ShadingSettings& settings, bool toon, RgbaImage& out,
                      Plane<float>* light_count = nullptr,
                      const std::atomic<bool>* cancel = nullptr) const;

 private:
  const GBuffer* gbuffer_ = nullptr;
  const FrameCamera* camera_ = nullptr;
  const LightSet* lights_ = nullptr;
  LightingOptions options_;
  TilePlanes planes_;  // the G-buffer's planes as prepare() found them
  LightingTileGrid grid_;
  std::vector<TileDepthBounds> bounds_;
  TileLightLists lists_;
  LightSoA soa_;
};

// One frame with a fresh pass: prepare, then shade (not toon).
LightingStats shadeGBuffer(const GBuffer& gbuffer, const FrameCamera& camera,
                           const LightSet& lights, const ShadingSettings& settings,
                           const LightingOptions& options, RgbaImage& out,
                           Plane<float>* light_count = nullptr);

// The Gouraud variant: the resolved vertex-lit colours (lighting/gouraud.h).
void copyGouraud(const GBuffer& gbuffer, RgbaImage& out);

}  // namespace tessera
