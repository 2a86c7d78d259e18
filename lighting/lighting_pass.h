// The lighting pass: SHADING.md's sum at every covered pixel, tile by tile
// in parallel, in Lauritzen's three steps:
//   computeTileDepthBounds (lighting/tile_bounds.h)
//   buildTileLightLists    (lighting/cull.h)
//   shade each tile         the SIMD kernel (lighting/shade_tile.h), or the
//                           exact scalar reference (lighting/shade_point.h)
// Toon lighting (quantized factors) runs on the scalar path over the same
// light lists; its outlines are a post pass (lighting/toon_outline.h).
#pragma once

#include "core/frame_camera.h"
#include "core/image.h"
#include "gbuffer/gbuffer.h"
#include "lighting/cull.h"
#include "lighting/light_terms.h"
#include "lighting/shade_tile.h"
#include "lighting/shading_settings.h"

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
  bool toon = false;
};

struct LightingStats {
  double bounds_ms = 0, cull_ms = 0, shade_ms = 0;
  uint64_t light_pixel_evaluations = 0;  // sum over covered pixels of their list length
  uint64_t covered_pixels = 0;
  double averageLightsPerPixel() const {
    return covered_pixels ? double(light_pixel_evaluations) / double(covered_pixels) : 0.0;
  }
};

// Writes the lit image (A = 1 on covered pixels) and, when light_count is
// given, the number of lights evaluated at each pixel (0 on background).
LightingStats shadeGBuffer(const GBuffer& gbuffer, const FrameCamera& camera,
                           const LightSet& lights, const ShadingSettings& settings,
                           const LightingOptions& options, RgbaImage& out,
                           Plane<float>* light_count = nullptr);

// The Gouraud variant: the resolved vertex-lit colours (lighting/gouraud.h).
void copyGouraud(const GBuffer& gbuffer, RgbaImage& out);

}  // namespace tessera
