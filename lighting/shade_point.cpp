#include "lighting/shade_point.h"

#include <algorithm>
#include <cmath>

namespace tessera {

LightFactors lightFactors(const SurfacePoint& sp, const PreparedLight& light,
                          const ShadingSettings& settings) {
  LightFactors f;
  Vec3 l;
  if (light.type == LightType::Distant) {
    l = -light.direction;
    f.weight = 1.0f;
  } else {
    const Vec3 to_light = light.position - sp.position;
    const float d = glm::length(to_light);
    if (!(d < light.radius)) return f;  // past the influence radius (SHADING.md)
    l = d > 0.0f ? to_light / d : sp.normal;  // a light at the point: head-on
    f.weight = attenuation(light.attenuation, light.range, d);
    if (light.type == LightType::Spot) {
      f.weight *= spotFactor(glm::dot(-l, light.direction), light.cos_inner, light.cos_outer,
                             light.spot_exponent, light.hard_edged);
    }
  }
  if (f.weight == 0.0f) return f;
  const float ln = glm::dot(l, sp.normal);
  if (ln <= 0.0f) return f;  // no diffuse, and no specular where l.n <= 0
  f.diffuse = ln;
  if (settings.specular == SpecularModel::Phong) {
    const Vec3 r = 2.0f * ln * sp.normal - l;
    f.specular = std::pow(std::max(glm::dot(r, sp.view), 0.0f), sp.shininess);
  } else {
    const Vec3 sum = l + sp.view;
    const float len = glm::length(sum);
    if (len > 0.0f) {
      const Vec3 h = sum / len;
      f.specular = std::pow(std::max(glm::dot(sp.normal, h), 0.0f),
                            settings.blinn_scale * sp.shininess);
    }
  }
  return f;
}

namespace {

// Sums light k = 0..count of the set: ids[k] when ids is given, else k.
template <class Transform>
Vec3 shadeWith(const SurfacePoint& sp, const LightSet& lights, const uint32_t* ids, size_t count,
               const ShadingSettings& settings, Transform transform) {
  Vec3 sum = sp.ke + sp.ka * lights.ambient;
  const bool gl_ambient = lights.ambient_mode == AmbientMode::OpenGL;
  for (size_t k = 0; k < count; ++k) {
    const PreparedLight& light = lights.lights[ids ? ids[k] : k];
    LightFactors f = lightFactors(sp, light, settings);
    if (f.weight == 0.0f) continue;
    if (gl_ambient) sum += f.weight * sp.ka * light.ambient;
    transform(f);
    sum += f.weight * (sp.kd * light.diffuse * f.diffuse + sp.ks * light.specular * f.specular);
  }
  return sum;
}

void exact(LightFactors&) {}

}  // namespace

Vec3 shadePoint(const SurfacePoint& sp, const LightSet& lights, const ShadingSettings& settings) {
  return shadeWith(sp, lights, nullptr, lights.lights.size(), settings, exact);
}

Vec3 shadePoint(const SurfacePoint& sp, const LightSet& lights, const uint32_t* ids, size_t count,
                const ShadingSettings& settings) {
  return shadeWith(sp, lights, ids, count, settings, exact);
}

float quantizeToonDiffuse(float diffuse, int bands) {
  if (bands <= 1) return diffuse > 0.0f ? 1.0f : 0.0f;
  if (!(diffuse > 0.0f)) return 0.0f;  // also NaN, which must not reach the int conversion
  if (diffuse >= 1.0f) return 1.0f;
  const int level = std::min(int(std::floor(diffuse * float(bands))), bands - 1);
  return float(std::max(level, 0)) / float(bands - 1);
}

Vec3 shadePointToon(const SurfacePoint& sp, const LightSet& lights, const uint32_t* ids,
                    size_t count, const ShadingSettings& settings) {
  const ToonSettings& toon = settings.toon;
  return shadeWith(sp, lights, ids, count, settings, [&](LightFactors& f) {
    f.diffuse = quantizeToonDiffuse(f.diffuse, toon.bands);
    f.specular = f.specular >= toon.specular_threshold ? 1.0f : 0.0f;
  });
}

Vec3 shadePointToon(const SurfacePoint& sp, const LightSet& lights,
                    const ShadingSettings& settings) {
  return shadePointToon(sp, lights, nullptr, lights.lights.size(), settings);
}

}  // namespace tessera
