// Gouraud shading, the lighting half: SHADING.md's sum at every vertex
// (vertex position, vertex normal), for the front side and, for two-sided
// lighting, the back side (normal flipped). The raster stage's resolve then
// interpolates these colours perspective-correctly.
#pragma once

#include <tessera/frame_camera.h>
#include "gbuffer/frame_geometry.h"
#include "lighting/light_terms.h"
#include <tessera/shading.h>

namespace tessera {

// Fills geometry.vertex_colour_front/back, in parallel.
void shadeVertices(FrameGeometry& geometry, const FrameCamera& camera, const LightSet& lights,
                   const ShadingSettings& settings);

}  // namespace tessera
