// Scenes for the lighting tests: random boxes on a floor under random
// point, spot and distant lights, rasterized once into a G-buffer.
#pragma once

#include <random>

#include <tessera/frame_camera.h>
#include <tessera/scene.h>
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "lighting/light_terms.h"

namespace tessera::testing {

inline Mesh boxMesh() {
  Mesh m;
  const Vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Vec3& f : n) {
    const Vec3 u = std::abs(f.y) > 0.5f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 v = glm::cross(f, u);
    const uint32_t base = uint32_t(m.positions.size());
    for (const Vec2 c : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)}) {
      m.positions.push_back(f + c.x * u + c.y * v);
      m.normals.push_back(f);
    }
    // Counter-clockwise seen from outside: (u, v, f) is right-handed.
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

struct LitScene {
  Scene scene;
  FrameCamera camera;
  GBuffer gbuffer;
};

// `lights` point and spot lights of bounded range plus two distant lights.
inline Scene randomLitScene(uint32_t seed, int lights, bool blinn_like_materials = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  Scene s;
  for (int k = 0; k < 4; ++k) {
    Material m = phongMaterial(Vec3(u01(rng), u01(rng), u01(rng)), Vec3(u01(rng)),
                               blinn_like_materials ? 8.0f : 1.0f + 200.0f * u01(rng));
    m.ambient = m.diffuse * 0.5f;
    m.emission = Vec3(0.01f * float(k));
    m.double_sided = k == 3;
    s.materials.push_back(m);
  }
  Mesh box = boxMesh();
  for (int k = 0; k < 4; ++k) {
    box.material = uint32_t(k);
    s.meshes.push_back(box);
  }
  Mat4 floor(1.0f);
  floor[0][0] = 20.0f;
  floor[1][1] = 0.1f;
  floor[2][2] = 20.0f;
  floor[3] = Vec4(0, -0.1f, -10.0f, 1);
  s.instances.push_back({0, floor});
  for (int k = 0; k < 30; ++k) {
    Mat4 m(0.3f + 0.7f * u01(rng));
    m[3] = Vec4(16.0f * u01(rng) - 8.0f, 1.0f * u01(rng), -20.0f * u01(rng), 1.0f);
    s.instances.push_back({uint32_t(k % 4), m});
  }
  for (int k = 0; k < lights; ++k) {
    Light l;
    l.type = k % 3 == 0 ? LightType::Spot : LightType::Point;
    l.position = Vec3(20.0f * u01(rng) - 10.0f, 0.2f + 3.0f * u01(rng), -24.0f * u01(rng) + 2.0f);
    l.diffuse = Vec3(u01(rng), u01(rng), u01(rng));
    l.specular = Vec3(u01(rng));
    l.ambient = Vec3(0.01f * u01(rng));
    l.attenuation = Vec3(1.0f, 0.5f * u01(rng), 0.2f + u01(rng));
    if (k % 2 == 0) l.range = 1.0f + 6.0f * u01(rng);
    l.direction = glm::normalize(Vec3(u01(rng) - 0.5f, -1.0f, u01(rng) - 0.5f));
    l.inner_cone = 0.3f * u01(rng);
    l.outer_cone = l.inner_cone + 0.05f + 0.9f * u01(rng);
    l.spot_exponent = k % 4 == 0 ? 2.0f * u01(rng) : 0.0f;
    s.lights.push_back(l);
  }
  for (int k = 0; k < 2; ++k) {
    Light d;
    d.type = LightType::Distant;
    d.direction = glm::normalize(Vec3(u01(rng) - 0.5f, -1.0f, u01(rng) - 0.5f));
    d.diffuse = d.specular = Vec3(0.2f);
    s.lights.push_back(d);
  }
  s.ambient = Vec3(0.02f);
  Camera c;
  c.yfov = 1.0f;
  c.znear = 0.1f;
  c.camera_to_world = glm::inverse(Mat4(1.0f));
  c.camera_to_world[3] = Vec4(0.0f, 3.0f, 4.0f, 1.0f);
  // Tilt the camera down 0.35 rad about +X.
  const float a = -0.35f;
  c.camera_to_world[1] = Vec4(0, std::cos(a), std::sin(a), 0);
  c.camera_to_world[2] = Vec4(0, -std::sin(a), std::cos(a), 0);
  s.camera = c;
  return s;
}

inline LitScene rasterize(Scene scene, int width, int height) {
  LitScene out{std::move(scene), {}, {}};
  out.camera = makeFrameCamera(*out.scene.camera, width, height);
  Expected<FrameGeometry> g = buildFrameGeometry(out.scene, out.camera);
  renderGBuffer(*g, out.camera, RasterSettings{}, out.gbuffer);
  return out;
}

}  // namespace tessera::testing
