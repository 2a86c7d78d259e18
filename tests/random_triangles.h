// A cloud of random triangles in front of a camera at the origin looking
// down -Z, for raster tests that need thousands of varied triangles: sizes
// from sub-pixel to a third of a small image, every 97th crossing the near
// plane, half of them in a second, double-sided mesh (so back faces are
// drawn). The same seed gives the same triangles.
#pragma once

#include <cstdint>
#include <random>

#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/scene.h>

#include "gbuffer/frame_geometry.h"

namespace tessera {

// Appends material 1 (double-sided), mesh 1 with an identity instance, and
// `triangles` triangles alternating between meshes 0 and 1 (the scene must
// have mesh 0 already).
inline void addRandomTriangles(Scene& scene, int triangles, uint32_t seed) {
  Material two_sided = phongMaterial(Vec3(0.2f, 0.7f, 0.3f), Vec3(0.5f), 32.0f);
  two_sided.double_sided = true;
  scene.materials.push_back(two_sided);
  scene.meshes.emplace_back();
  scene.meshes[1].material = 1;
  scene.instances.push_back(MeshInstance{1, Mat4(1.0f)});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int t = 0; t < triangles; ++t) {
    Mesh& mesh = scene.meshes[t % 2];
    const Vec3 c(3.0f * u(rng), 2.5f * u(rng), -6.0f + 4.0f * u(rng));
    const float size = 0.05f + 0.7f * (u(rng) + 1.0f);
    for (int k = 0; k < 3; ++k) {
      Vec3 p = c + size * Vec3(u(rng), u(rng), u(rng));
      if (t % 97 == 0 && k == 0) p.z = 1.0f;  // some cross the near plane
      mesh.indices.push_back(uint32_t(mesh.positions.size()));
      mesh.positions.push_back(p);
      mesh.normals.push_back(glm::normalize(Vec3(u(rng), u(rng), 1.5f)));
    }
  }
}

// A whole scene of them: a single-sided Phong mesh 0, then
// addRandomTriangles, seen by a perspective camera at the origin with
// vertical field of view yfov.
inline Scene randomTriangleScene(int triangles, uint32_t seed, float yfov) {
  Scene scene;
  scene.materials.push_back(phongMaterial(Vec3(0.8f), Vec3(0.2f), 8.0f));
  scene.meshes.emplace_back();
  scene.instances.push_back({0, Mat4(1.0f)});
  addRandomTriangles(scene, triangles, seed);
  Camera cam;
  cam.yfov = yfov;
  scene.camera = cam;
  return scene;
}

// Gouraud colours for every vertex of g, front and back side, in
// [0.1, 2): distinct per vertex and side, so that a wrong weight, vertex or
// side shows in the resolved bits.
inline void addRandomGouraudColours(FrameGeometry& g, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.1f, 2.0f);
  for (size_t v = 0; v < g.vertexCount(); ++v) {
    g.vertex_colour_front.push_back(Vec3(u(rng), u(rng), u(rng)));
    g.vertex_colour_back.push_back(Vec3(u(rng), u(rng), u(rng)));
  }
}

}  // namespace tessera
