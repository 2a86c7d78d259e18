#include "gpu_lights.h"

#include <algorithm>
#include <cmath>

namespace tessera::llvmpipe {

float influenceRadius(const Light& light) {
  const float m = std::max({light.diffuse.x, light.diffuse.y, light.diffuse.z,
                            light.specular.x, light.specular.y, light.specular.z});
  const float t = 1024.0f * m;
  const float a = light.attenuation.x, b = light.attenuation.y, c = light.attenuation.z;
  float r;
  if (m <= 0.0f || a >= t) {
    r = 0.0f;
  } else if (c > 0.0f) {
    r = (-b + std::sqrt(b * b + 4.0f * c * (t - a))) / (2.0f * c);
  } else if (b > 0.0f) {
    r = (t - a) / b;
  } else {
    r = kInfinity;
  }
  return std::min(r, light.range);
}

namespace {

GpuLight pack(const Light& l) {
  const float type = l.type == LightType::Distant ? 0.0f : l.type == LightType::Point ? 1.0f : 2.0f;
  const Vec3 s = glm::normalize(l.direction);
  // std::isinf: a radius or range without bound goes to the shader as a
  // huge float (every distance is below it) or as "no range" (-1).
  const float radius = std::isinf(influenceRadius(l)) ? 3.0e38f : influenceRadius(l);
  const float range = std::isinf(l.range) ? -1.0f : l.range;
  return GpuLight{{l.position.x, l.position.y, l.position.z, type,
                   s.x, s.y, s.z, range,
                   l.ambient.x, l.ambient.y, l.ambient.z, radius,
                   l.diffuse.x, l.diffuse.y, l.diffuse.z, std::cos(l.inner_cone),
                   l.specular.x, l.specular.y, l.specular.z, std::cos(l.outer_cone),
                   l.attenuation.x, l.attenuation.y, l.attenuation.z, l.spot_exponent}};
}

}  // namespace

GpuLightSet packLights(const Scene& scene, const FrameCamera& camera) {
  GpuLightSet set;
  std::vector<Light> rig;
  const std::vector<Light>* lights = &scene.lights;
  set.ambient = scene.ambient;
  if (scene.lights.empty() && scene.ambient == Vec3(0.0f)) {
    set.default_rig = true;
    set.ambient = Vec3(0.1f);
    Light l;
    l.type = LightType::Distant;
    l.ambient = Vec3(0.0f);
    l.diffuse = l.specular = Vec3(1.0f);
    l.direction = glm::normalize(camera.forward - 0.5f * camera.up + 0.25f * camera.right);
    rig.push_back(l);
    lights = &rig;
  }
  for (const Light& l : *lights) {
    set.ambient += l.ambient;  // seed mode: A_i = 1 for every light
    if (l.type != LightType::Ambient) set.lights.push_back(pack(l));
  }
  return set;
}

}  // namespace tessera::llvmpipe
