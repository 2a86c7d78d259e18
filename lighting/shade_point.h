// SHADING.md's sum at one surface point: the scalar reference every
// lighting path (per pixel, per vertex, per polygon, toon) is built on.
#pragma once

#include <cstddef>
#include <cstdint>

#include <tessera/math.h>
#include "lighting/light_terms.h"
#include <tessera/shading.h>

namespace tessera {

struct SurfacePoint {
  Vec3 position;
  Vec3 normal;  // unit, already facing the viewer for a drawn back face
  Vec3 view;    // unit, toward the eye
  Vec3 ka, kd, ks, ke;
  float shininess = 1.0f;
};

// The diffuse and specular factors of one light at a point, before colours:
// the sum adds weight * (kd Ld diffuse + ks Ls specular) + ambient_weight * ka La.
struct LightFactors {
  float weight = 0.0f;          // f_att * spot (0: the light does not reach)
  float diffuse = 0.0f;         // max(l.n, 0)
  float specular = 0.0f;        // S_i (0 whenever l.n <= 0)
};

LightFactors lightFactors(const SurfacePoint& sp, const PreparedLight& light,
                          const ShadingSettings& settings);

// I(p) of SHADING.md, over every light of the set, or over the listed ones
// (a tile's light list: the ambient constant is always included).
Vec3 shadePoint(const SurfacePoint& sp, const LightSet& lights, const ShadingSettings& settings);
Vec3 shadePoint(const SurfacePoint& sp, const LightSet& lights, const uint32_t* ids, size_t count,
                const ShadingSettings& settings);

// The toon variant: diffuse factor quantized to settings.toon.bands levels,
// specular factor thresholded (SHADING.md "Shading variants").
Vec3 shadePointToon(const SurfacePoint& sp, const LightSet& lights,
                    const ShadingSettings& settings);
Vec3 shadePointToon(const SurfacePoint& sp, const LightSet& lights, const uint32_t* ids,
                    size_t count, const ShadingSettings& settings);

// Quantizes max(l.n, 0) in [0, 1] to `bands` levels 0, 1/(bands-1), ..., 1.
float quantizeToonDiffuse(float diffuse, int bands);

}  // namespace tessera
