// computeTangents (core/scene.h): per-vertex tangent frames for normal maps
// when the file has no TANGENT attribute.
#include <cmath>

#include <tessera/scene.h>

namespace tessera {

void computeTangents(Mesh& mesh, int set) {
  const std::vector<Vec2>& uv = set == 1 ? mesh.texcoords1 : mesh.texcoords;
  const size_t n = mesh.positions.size();
  mesh.tangents.assign(n, Vec4(1.0f, 0.0f, 0.0f, 1.0f));
  if (uv.size() != n || mesh.normals.size() != n) return;
  std::vector<Vec3> t(n, Vec3(0.0f)), b(n, Vec3(0.0f));
  for (size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
    const uint32_t i0 = mesh.indices[k], i1 = mesh.indices[k + 1], i2 = mesh.indices[k + 2];
    const Vec3 e1 = mesh.positions[i1] - mesh.positions[i0];
    const Vec3 e2 = mesh.positions[i2] - mesh.positions[i0];
    const Vec2 d1 = uv[i1] - uv[i0], d2 = uv[i2] - uv[i0];
    const float det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::fabs(det) > 0.0f) || !std::isfinite(det)) continue;
    // dP/du and dP/dv scaled by the UV area's sign only, so each triangle
    // weighs by its position-space area (|e1 x e2| scale of the solution).
    const float r = det > 0.0f ? 1.0f : -1.0f;
    const float inv = 1.0f / std::fabs(det);
    const float area = 0.5f * glm::length(glm::cross(e1, e2));
    Vec3 tu = (e1 * d2.y - e2 * d1.y) * r;
    Vec3 tv = (e2 * d1.x - e1 * d2.x) * r;
    const float lu = glm::length(tu), lv = glm::length(tv);
    if (!(lu > 0.0f) || !(lv > 0.0f) || !std::isfinite(lu * lv * inv)) continue;
    tu *= area / lu;
    tv *= area / lv;
    for (uint32_t i : {i0, i1, i2}) {
      t[i] += tu;
      b[i] += tv;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const Vec3 nrm = mesh.normals[i];
    Vec3 tan = t[i] - nrm * glm::dot(nrm, t[i]);
    float len = glm::length(tan);
    if (!(len > 1e-20f) || !std::isfinite(len)) {
      // Any perpendicular: the axis least aligned with the normal, crossed.
      const Vec3 axis = std::fabs(nrm.x) < 0.9f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
      tan = glm::cross(axis, nrm);
      len = glm::length(tan);
      if (!(len > 0.0f)) continue;
    }
    tan /= len;
    // glTF's v runs down the image while a normal map's +Y is up the image,
    // so an unmirrored mapping has B = cross(N, T) = -dP/dv: w = +1.
    const float w = glm::dot(glm::cross(nrm, tan), b[i]) > 0.0f ? -1.0f : 1.0f;
    mesh.tangents[i] = Vec4(tan, w);
  }
}

}  // namespace tessera
