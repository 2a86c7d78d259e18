// The lighting pass: SHADING.md's sum at every covered pixel of the
// G-buffer, in parallel over lighting tiles. Per-pixel (Phong shading) and
// toon variants; every light is evaluated at every pixel for now (per-tile
// light culling comes with its own tile_bounds/cull steps).
#pragma once

#include "core/frame_camera.h"
#include "core/image.h"
#include "gbuffer/gbuffer.h"
#include "lighting/light_terms.h"
#include "lighting/shading_settings.h"

namespace tessera {

inline constexpr int kDefaultLightingTile = 16;

// Phong shading (toon = false) or the toon variant's quantized lighting
// (toon = true, without outlines; see lighting/toon_outline.h).
void shadeGBuffer(const GBuffer& gbuffer, const FrameCamera& camera, const LightSet& lights,
                  const ShadingSettings& settings, bool toon, RgbaImage& out);

// The Gouraud variant: the resolved vertex-lit colours (lighting/gouraud.h).
void copyGouraud(const GBuffer& gbuffer, RgbaImage& out);

}  // namespace tessera
