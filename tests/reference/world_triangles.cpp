#include "world_triangles.h"

namespace reference {

std::vector<RefTriangle> worldTriangles(const tessera::Scene& scene) {
  std::vector<RefTriangle> out;
  for (const tessera::MeshInstance& inst : scene.instances) {
    const tessera::Mesh& mesh = scene.meshes[inst.mesh];
    glm::dmat4 m(1.0);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = inst.object_to_world[c][r];
    const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(m)));
    const bool mirror = glm::determinant(glm::dmat3(m)) < 0.0;
    // Missing normals: area-weighted vertex normals in the mesh's own space
    // (each triangle adds its unnormalized cross product); (0, 0, 1) for a
    // vertex on no triangle.
    std::vector<D3> normals(mesh.positions.size(), D3(0.0));
    for (size_t k = 0; k < mesh.positions.size(); ++k) {
      if (!mesh.normals.empty()) normals[k] = d3(mesh.normals[k]);
    }
    if (mesh.normals.empty()) {
      for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        const D3 cr = glm::cross(d3(mesh.positions[b]) - d3(mesh.positions[a]),
                                 d3(mesh.positions[c]) - d3(mesh.positions[a]));
        normals[a] += cr;
        normals[b] += cr;
        normals[c] += cr;
      }
      for (D3& n : normals) n = glm::length(n) > 0.0 ? glm::normalize(n) : D3(0, 0, 1);
    }
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      RefTriangle tri;
      tri.material = mesh.material;
      tri.colored = !mesh.colors.empty();
      for (int k = 0; k < 3; ++k) {
        const uint32_t i = mesh.indices[t + size_t(k)];
        RefVertex& v = tri.v[k];
        v.p = D3(m * D4(d3(mesh.positions[i]), 1.0));
        v.n = glm::normalize(nm * normals[i]);
        if (!mesh.texcoords.empty()) v.uv[0] = d2(mesh.texcoords[i]);
        if (!mesh.texcoords1.empty()) v.uv[1] = d2(mesh.texcoords1[i]);
        if (!mesh.colors.empty()) v.color = d4(mesh.colors[i]);
      }
      if (mirror) std::swap(tri.v[1], tri.v[2]);
      tri.centre = (tri.v[0].p + tri.v[1].p + tri.v[2].p) / 3.0;
      for (const RefVertex& v : tri.v) tri.radius = std::max(tri.radius, glm::length(v.p - tri.centre));
      tri.radius = tri.radius * (1.0 + 1e-9) + 1e-12;
      out.push_back(tri);
    }
  }
  return out;
}

}  // namespace reference
