// The benchmark scenes built in code (the many-light field is
// many_lights_scene.h): each stresses a different part of the rasterizer.
//
//   tinyTriangles    1M triangles of about 2 px each (a jittered grid):
//                    per-triangle cost, the small-triangle path
//   sphereField      UV spheres over a ground plane: (20, 25) is 400 spheres
//                    of 25 x 12 quads, 240,000 triangles; (20, 56) 1,254,400
//   largeOverdraw    1k triangles of 1/60 to 1/5 of the screen at random
//                    depths (overdraw about 50): the block walk and depth test
#pragma once

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include <tessera/scene.h>

namespace tessera::bench {

inline constexpr int kWidth = 1920, kHeight = 1080;

inline Camera lookingDownZ() {
  Camera c;
  c.yfov = 1.0471975512f;  // 60 degrees
  c.znear = 0.1f;
  c.camera_to_world = Mat4(1.0f);
  return c;
}

// A 1000 x 500 grid of jittered quads (two triangles each) filling the view
// at distance 2, gently rippled in depth: 1M triangles of about 2 px.
inline Scene tinyTriangles() {
  Scene s;
  s.materials.push_back(phongMaterial(Vec3(0.7f), Vec3(0.3f), 32.0f));
  Mesh m;
  constexpr int kCols = 1000, kRows = 500;
  const float half_h = 2.0f * std::tan(0.5f * 1.0471975512f);
  const float half_w = half_h * float(kWidth) / float(kHeight);
  std::mt19937 rng(5u);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  for (int r = 0; r <= kRows; ++r) {
    for (int c = 0; c <= kCols; ++c) {
      const bool border = r == 0 || c == 0 || r == kRows || c == kCols;
      const float u = (float(c) + (border ? 0.0f : jitter(rng))) / kCols;
      const float v = (float(r) + (border ? 0.0f : jitter(rng))) / kRows;
      const float x = (2.0f * u - 1.0f) * half_w, y = (2.0f * v - 1.0f) * half_h;
      m.positions.push_back(Vec3(x, y, -2.0f + 0.05f * std::sin(9.0f * x) * std::cos(7.0f * y)));
      m.normals.push_back(Vec3(0, 0, 1));
    }
  }
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const uint32_t a = uint32_t(r * (kCols + 1) + c), b = a + uint32_t(kCols + 1);
      m.indices.insert(m.indices.end(), {a, a + 1, b + 1, a, b + 1, b});
    }
  }
  s.meshes.push_back(std::move(m));
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  s.camera = lookingDownZ();
  return s;
}

// A grid of UV spheres over a ground plane.
inline Scene sphereField(int spheres_per_side, int segments) {
  Scene s;
  s.materials.push_back(phongMaterial(Vec3(0.7f), Vec3(0.3f), 32.0f, Vec3(0.7f)));
  Mesh sphere;
  const int rings = segments / 2;
  for (int r = 0; r <= rings; ++r) {
    for (int g = 0; g <= segments; ++g) {
      const float theta = kPi * float(r) / float(rings), phi = 2.0f * kPi * float(g) / float(segments);
      const Vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      sphere.positions.push_back(n);
      sphere.normals.push_back(n);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int g = 0; g < segments; ++g) {
      const uint32_t a = uint32_t(r * (segments + 1) + g), b = a + uint32_t(segments + 1);
      sphere.indices.insert(sphere.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  }
  s.meshes.push_back(sphere);
  for (int i = 0; i < spheres_per_side; ++i) {
    for (int j = 0; j < spheres_per_side; ++j) {
      Mat4 m(0.4f);
      m[3] = Vec4(float(i) - spheres_per_side / 2.0f, 0.4f, -float(j), 1.0f);
      s.instances.push_back(MeshInstance{0, m});
    }
  }
  Camera c;
  c.yfov = 0.9f;
  c.znear = 0.1f;
  c.camera_to_world = glm::inverse(glm::lookAt(Vec3(0, 6, 6), Vec3(0, 0, -8), Vec3(0, 1, 0)));
  s.camera = c;
  return s;
}

// 1k big double-sided triangles at random depths in front of the camera.
inline Scene largeOverdraw() {
  Scene s;
  Material m = phongMaterial(Vec3(0.5f, 0.6f, 0.7f), Vec3(0.3f), 16.0f);
  m.double_sided = true;
  s.materials.push_back(m);
  Mesh mesh;
  std::mt19937 rng(11u);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), size(0.2f, 0.6f), depth(3.0f, 12.0f);
  const float half_h = std::tan(0.5f * 1.0471975512f), half_w = half_h * float(kWidth) / kHeight;
  for (int t = 0; t < 1000; ++t) {
    const float z = depth(rng), r = size(rng);
    const Vec2 c(u(rng) * half_w * 0.6f, u(rng) * half_h * 0.6f);
    for (int k = 0; k < 3; ++k) {
      const float a = 2.0f * kPi * (float(k) + 0.3f * u(rng)) / 3.0f;
      const Vec2 p = c + r * Vec2(std::cos(a) * half_w, std::sin(a) * half_h);
      mesh.indices.push_back(uint32_t(mesh.positions.size()));
      mesh.positions.push_back(Vec3(p * z, -z + 0.5f * u(rng)));
      mesh.normals.push_back(Vec3(0, 0, 1));
    }
  }
  s.meshes.push_back(std::move(mesh));
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  s.camera = lookingDownZ();
  return s;
}

}  // namespace tessera::bench
