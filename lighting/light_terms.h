// The per-light factors of SHADING.md: distance attenuation with the range
// window, the spot factor, and the influence radius used for culling.
// Lights are prepared once per frame into PreparedLight (cosines and the
// radius precomputed), the form the shading kernels read.
#pragma once

#include <vector>

#include <tessera/light.h>
#include <tessera/math.h>
#include <tessera/shading.h>

namespace tessera {

// A contribution below this is dropped (SHADING.md "influence radius").
inline constexpr float kInfluenceCutoff = 1.0f / 1024.0f;

// f_att(d) = 1/(a + b d + c d^2), times clamp(1 - (d/R)^4, 0, 1)^2 for a finite range R.
float attenuation(const Vec3& abc, float range, float d);

// The smallest d with max(Ld, Ls) * f_att(d) <= 1/1024 from the quadratic,
// capped at the range; infinite when b = c = 0 (and a is too small).
float influenceRadius(const Light& light);

// cone * max(cos theta, 0)^e with cos theta = dot(-l, s); see SHADING.md.
float spotFactor(float cos_theta, float cos_inner, float cos_outer, float exponent,
                 bool hard_edged);

struct PreparedLight {
  LightType type;  // Distant, Point or Spot (ambient lights are folded away)
  Vec3 ambient, diffuse, specular;
  Vec3 position;
  Vec3 direction;  // s, unit
  Vec3 attenuation;
  float range;
  float radius;    // influence radius
  float cos_inner, cos_outer, spot_exponent;
  bool hard_edged;  // theta_i >= theta_o
};

// Everything the lighting kernels need from the scene's lights.
struct LightSet {
  std::vector<PreparedLight> lights;  // point, spot and distant
  // La_scene plus ambient lights, plus every light's La in the Seed mode
  // (A_i = 1 folds the per-light ambient into one constant per frame).
  Vec3 ambient{0.0f};
  AmbientMode ambient_mode = AmbientMode::Seed;
};

LightSet prepareLights(const std::vector<Light>& lights, const Vec3& scene_ambient,
                       AmbientMode mode);

}  // namespace tessera
