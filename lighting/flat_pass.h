// Flat shading, a post pass over the G-buffer: one colour per polygon, the
// sum evaluated once at the primitive's centroid with its face normal
// normalize((p2 - p1) x (p3 - p1)) (flipped toward the viewer for a drawn
// back face). Only primitives that are visible are lit.
#pragma once

#include <tessera/frame_camera.h>
#include <tessera/image.h>
#include "gbuffer/frame_geometry.h"
#include <tessera/gbuffer.h>
#include "lighting/light_terms.h"
#include <tessera/shading.h>

namespace tessera {

void shadeFlat(const GBuffer& gbuffer, const FrameGeometry& geometry, const FrameCamera& camera,
               const LightSet& lights, const ShadingSettings& settings, RgbaImage& out);

}  // namespace tessera
