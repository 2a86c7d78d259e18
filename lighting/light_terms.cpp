#include "lighting/light_terms.h"

#include <algorithm>
#include <cmath>

namespace tessera {

float attenuation(const Vec3& abc, float range, float d) {
  float f = 1.0f / (abc.x + abc.y * d + abc.z * d * d);
  if (std::isfinite(range)) {
    const float q = d / range;
    const float window = std::clamp(1.0f - q * q * q * q, 0.0f, 1.0f);
    f *= window * window;
  }
  return f;
}

float influenceRadius(const Light& light) {
  if (light.type == LightType::Distant || light.type == LightType::Ambient) return kInfinity;
  const float m = std::max(maxComponent(light.diffuse), maxComponent(light.specular));
  const double a = light.attenuation.x, b = light.attenuation.y, c = light.attenuation.z;
  // Solve a + b d + c d^2 = m / cutoff for the smallest d >= 0.
  const double target = double(m) / kInfluenceCutoff;
  double d;
  if (m <= 0.0f || a >= target) {
    d = 0.0;
  } else if (c > 0.0) {
    d = (-b + std::sqrt(b * b + 4.0 * c * (target - a))) / (2.0 * c);
  } else if (b > 0.0) {
    d = (target - a) / b;
  } else {
    d = double(kInfinity);
  }
  return std::min(float(d), light.range);
}

float spotFactor(float cos_theta, float cos_inner, float cos_outer, float exponent,
                 bool hard_edged) {
  float cone;
  if (hard_edged) {
    cone = cos_theta >= cos_outer ? 1.0f : 0.0f;
  } else {
    const float t = std::clamp((cos_theta - cos_outer) / (cos_inner - cos_outer), 0.0f, 1.0f);
    cone = t * t;
  }
  if (cone == 0.0f) return 0.0f;
  return cone * std::pow(std::max(cos_theta, 0.0f), exponent);  // pow(0, 0) is 1
}

LightSet prepareLights(const std::vector<Light>& lights, const Vec3& scene_ambient,
                       AmbientMode mode) {
  LightSet set;
  set.ambient = scene_ambient;
  set.ambient_mode = mode;
  for (const Light& l : lights) {
    if (l.type == LightType::Ambient) {
      set.ambient += l.ambient;
      continue;
    }
    if (mode == AmbientMode::Seed) set.ambient += l.ambient;
    PreparedLight p;
    p.type = l.type;
    p.ambient = l.ambient;
    p.diffuse = l.diffuse;
    p.specular = l.specular;
    p.position = l.position;
    const float len = glm::length(l.direction);
    p.direction = len > 0.0f ? l.direction / len : Vec3(0.0f, 0.0f, -1.0f);
    p.attenuation = l.attenuation;
    p.range = l.range;
    p.radius = influenceRadius(l);
    p.cos_inner = std::cos(l.inner_cone);
    p.cos_outer = std::cos(l.outer_cone);
    p.spot_exponent = l.spot_exponent;
    p.hard_edged = l.inner_cone >= l.outer_cone;
    set.lights.push_back(p);
  }
  return set;
}

}  // namespace tessera
