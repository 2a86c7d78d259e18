// The many-light benchmark scene (issue 5): a ground plane and a field of
// spheres and boxes of about 250k triangles, with N point and spot lights
// of bounded range scattered over the field, seen at 1920x1080.
#pragma once

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include <tessera/scene.h>

namespace tessera::bench {

inline constexpr float kFieldSize = 48.0f;  // the field is kFieldSize x kFieldSize units

inline Mesh uvSphere(int segments) {
  Mesh m;
  const int rings = segments / 2;
  for (int r = 0; r <= rings; ++r) {
    for (int g = 0; g <= segments; ++g) {
      const float theta = kPi * float(r) / float(rings);
      const float phi = 2.0f * kPi * float(g) / float(segments);
      const Vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                   std::sin(theta) * std::sin(phi));
      m.positions.push_back(n);
      m.normals.push_back(n);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int g = 0; g < segments; ++g) {
      const uint32_t a = uint32_t(r * (segments + 1) + g), b = a + uint32_t(segments + 1);
      m.indices.insert(m.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  }
  return m;
}

inline Mesh box() {
  Mesh m;
  const Vec3 faces[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Vec3& f : faces) {
    const Vec3 u = std::abs(f.y) > 0.5f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 v = glm::cross(f, u);
    const uint32_t base = uint32_t(m.positions.size());
    for (const Vec2 c : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)}) {
      m.positions.push_back(f + c.x * u + c.y * v);
      m.normals.push_back(f);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

// 160 spheres of 40 x 20 segments (1,600 triangles each), 200 boxes and the
// ground: 258,402 triangles.
inline Scene fieldScene() {
  Scene s;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int k = 0; k < 6; ++k) {
    Material m = phongMaterial(Vec3(0.3f + 0.6f * u(rng), 0.3f + 0.6f * u(rng), 0.3f + 0.6f * u(rng)),
                               Vec3(0.2f + 0.5f * u(rng)), 8.0f + 120.0f * u(rng));
    m.ambient = m.diffuse;
    s.materials.push_back(m);
  }
  Mesh ground;
  const float h = kFieldSize;
  ground.positions = {{-h, 0, h}, {h, 0, h}, {h, 0, -h}, {-h, 0, -h}};
  ground.normals.assign(4, Vec3(0, 1, 0));
  ground.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(ground);
  s.instances.push_back({0, Mat4(1.0f)});
  for (int k = 0; k < 6; ++k) {
    Mesh sphere = uvSphere(40);
    sphere.material = uint32_t(k);
    s.meshes.push_back(sphere);
    Mesh b = box();
    b.material = uint32_t(k);
    s.meshes.push_back(b);
  }
  const float half = kFieldSize / 2.0f;
  for (int k = 0; k < 160; ++k) {  // spheres: 160 x 1600 = 256,000 triangles
    const float r = 0.3f + 0.7f * u(rng);
    Mat4 m = glm::translate(Mat4(1.0f), Vec3(kFieldSize * u(rng) - half, r, -kFieldSize * u(rng) + half));
    s.instances.push_back({uint32_t(1 + 2 * (k % 6)), glm::scale(m, Vec3(r))});
  }
  for (int k = 0; k < 200; ++k) {  // boxes
    const float r = 0.2f + 0.6f * u(rng);
    Mat4 m = glm::translate(Mat4(1.0f), Vec3(kFieldSize * u(rng) - half, r, -kFieldSize * u(rng) + half));
    m = glm::rotate(m, 6.28f * u(rng), Vec3(0, 1, 0));
    s.instances.push_back({uint32_t(2 + 2 * (k % 6)), glm::scale(m, Vec3(r))});
  }
  s.ambient = Vec3(0.02f);
  Camera c;
  c.yfov = 0.9f;
  c.znear = 0.1f;
  c.zfar = 200.0f;
  c.camera_to_world = glm::inverse(glm::lookAt(Vec3(0, 14, half + 8), Vec3(0, 0, -4), Vec3(0, 1, 0)));
  s.camera = c;
  return s;
}

// n lights (3 point : 1 spot) over the field, their range shrinking with
// the count so that about the same number reach each surface point.
inline void addFieldLights(Scene& s, int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float area = kFieldSize * kFieldSize;
  const float range = std::clamp(2.5f * std::sqrt(area / float(n)), 0.12f, 12.0f);
  const float half = kFieldSize / 2.0f;
  s.lights.clear();
  for (int k = 0; k < n; ++k) {
    Light l;
    l.type = k % 4 == 3 ? LightType::Spot : LightType::Point;
    l.position = Vec3(kFieldSize * u(rng) - half, 0.1f + range * (0.2f + 0.6f * u(rng)),
                      -kFieldSize * u(rng) + half);
    l.diffuse = Vec3(0.4f + 0.6f * u(rng), 0.4f + 0.6f * u(rng), 0.4f + 0.6f * u(rng));
    l.specular = l.diffuse;
    l.attenuation = Vec3(1.0f, 0.7f / range, 1.8f / (range * range));
    l.range = range;
    l.direction = glm::normalize(Vec3(u(rng) - 0.5f, -1.0f, u(rng) - 0.5f));
    l.inner_cone = 0.3f;
    l.outer_cone = 0.7f;
    s.lights.push_back(l);
  }
}

}  // namespace tessera::bench
