// Area-weighted vertex normals for meshes whose file has none (SCENES.md).
// Each face adds its unnormalized cross product, whose length is twice its
// area, to its three vertices; large faces therefore outweigh small ones.
#include <cmath>

#include "core/check.h"
#include <tessera/scene.h>

namespace tessera {

void computeVertexNormals(Mesh& mesh) {
  const size_t vertex_count = mesh.positions.size();
  // Doubles, so that large coordinates neither overflow nor cancel.
  std::vector<DVec3> sums(vertex_count, DVec3(0.0));
  const size_t triangle_count = mesh.indices.size() / 3;
  for (size_t t = 0; t < triangle_count; ++t) {
    const uint32_t i0 = mesh.indices[3 * t];
    const uint32_t i1 = mesh.indices[3 * t + 1];
    const uint32_t i2 = mesh.indices[3 * t + 2];
    TESSERA_CHECK_LT(i0, vertex_count);
    TESSERA_CHECK_LT(i1, vertex_count);
    TESSERA_CHECK_LT(i2, vertex_count);
    const DVec3 p0(mesh.positions[i0]);
    const DVec3 face = glm::cross(DVec3(mesh.positions[i1]) - p0, DVec3(mesh.positions[i2]) - p0);
    sums[i0] += face;
    sums[i1] += face;
    sums[i2] += face;
  }

  mesh.normals.resize(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const double length = glm::length(sums[v]);
    // A vertex on no face (or only degenerate ones) still needs a unit normal.
    mesh.normals[v] =
        (length > 0.0 && std::isfinite(length)) ? Vec3(sums[v] / length) : Vec3(0.0f, 0.0f, 1.0f);
  }
}

}  // namespace tessera
