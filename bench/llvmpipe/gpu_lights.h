// The scene's lights as the lighting shader reads them (shaders.h's Light,
// six vec4 = 96 bytes each): ambient lights and, in the seed ambient mode
// (Tessera's default), every light's La folded into one ambient colour; the
// influence radius and the cone cosines computed once, as Tessera does
// (docs/shading-model.md sections 2 and 3).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <tessera/frame_camera.h>
#include <tessera/scene.h>

namespace tessera::llvmpipe {

struct GpuLight {
  std::array<float, 24> data;  // the six vec4 of shaders.h's Light
};

struct GpuLightSet {
  std::vector<GpuLight> lights;  // distant, point and spot
  Vec3 ambient{0.0f};            // La_scene + ambient lights + every La (seed mode)
  bool default_rig = false;      // the scene had no lights and no ambient
};

// SCENES.md's default rig applies as in Tessera's renderer: a scene with no
// lights and no ambient gets an ambient of 0.1 and one distant light from
// over the viewer's shoulder.
GpuLightSet packLights(const Scene& scene, const FrameCamera& camera);

// docs/shading-model.md 2.3: the smallest d with max(Ld, Ls) f_att(d) <= 1/1024
// from the quadratic, capped at the range.
float influenceRadius(const Light& light);

}  // namespace tessera::llvmpipe
