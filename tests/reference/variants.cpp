#include "variants.h"

#include "intersect.h"

namespace reference {

VertexColours gouraudColours(const tessera::Scene& scene, const RefTriangle& tri,
                             const RefCamera& cam, const LightRig& rig, const LightingOptions& o) {
  const tessera::Material& m = scene.materials[tri.material];
  VertexColours c;
  Unsure unsure;
  for (int i = 0; i < 3; ++i) {
    const RefVertex& v = tri.v[i];
    D3 w(0.0);
    w[i] = 1.0;
    const Coefficients k = pointCoefficients(scene, tri, w, unsure);
    c.front[i] = shade(v.p, v.n, cam.viewDir(v.p), k, rig, o, unsure);
    if (m.double_sided) c.back[i] = shade(v.p, -v.n, cam.viewDir(v.p), k, rig, o, unsure);
  }
  c.unsure = unsure.set;
  return c;
}

FlatColour flatColour(const tessera::Scene& scene, const RefTriangle& tri, const RefCamera& cam,
                      const LightRig& rig, const LightingOptions& o) {
  Unsure unsure;
  const Coefficients k = pointCoefficients(scene, tri, D3(1.0 / 3.0), unsure);
  const D3 centroid = (tri.v[0].p + tri.v[1].p + tri.v[2].p) / 3.0;
  const D3 n = faceNormal(tri);
  FlatColour c;
  c.front = shade(centroid, n, cam.viewDir(centroid), k, rig, o, unsure);
  c.back = shade(centroid, -n, cam.viewDir(centroid), k, rig, o, unsure);
  c.unsure = unsure.set;
  return c;
}

std::vector<char> toonOutlines(const std::vector<OutlineInput>& px, int width, int height,
                               const OutlineOptions& o, std::vector<char>& unsure) {
  std::vector<char> paint(px.size(), 0);
  unsure.assign(px.size(), 0);
  const int w = o.width;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const OutlineInput& P = px[size_t(y) * size_t(width) + size_t(x)];
      if (!P.covered || w <= 0) continue;
      bool sure_edge = false, doubt = false;
      for (int dy = -w; dy <= w; ++dy) {
        for (int dx = -w; dx <= w; ++dx) {
          if (std::abs(dx) + std::abs(dy) > w || (dx == 0 && dy == 0)) continue;
          const int qx = x + dx, qy = y + dy;
          if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
          const OutlineInput& Q = px[size_t(qy) * size_t(width) + size_t(qx)];
          if (Q.ambiguous) doubt = true;  // its coverage, depth and normal may differ
          if (!Q.covered) {
            sure_edge = sure_edge || !Q.ambiguous;
            continue;
          }
          const double zp = P.z, zq = Q.z;
          const double limit = o.depth * std::max(zp, 1e-6);
          const double dot = glm::dot(P.n, Q.n);
          const bool edge_q = zp <= zq && (zq - zp > limit || dot < o.normal);
          Unsure u;
          // Which of the two is nearer only matters through the normal test
          // (at equal depth the depth test fails either way).
          if (dot < o.normal) u.near(zp, zq, 1e-5);
          if (zp <= zq) {
            u.near(zq - zp, limit, 1e-4, 0.0);
            u.near(dot, o.normal, 1e-4);
          }
          if (edge_q && !u.set && !Q.ambiguous) sure_edge = true;
          doubt = doubt || u.set;
        }
      }
      const bool edge = sure_edge || [&] {
        // Recompute plainly for the unsure case: the reference's own answer.
        for (int dy = -w; dy <= w; ++dy) {
          for (int dx = -w; dx <= w; ++dx) {
            if (std::abs(dx) + std::abs(dy) > w || (dx == 0 && dy == 0)) continue;
            const int qx = x + dx, qy = y + dy;
            if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
            const OutlineInput& Q = px[size_t(qy) * size_t(width) + size_t(qx)];
            if (!Q.covered) return true;
            if (P.z <= Q.z && (Q.z - P.z > o.depth * std::max(P.z, 1e-6) ||
                               glm::dot(P.n, Q.n) < o.normal))
              return true;
          }
        }
        return false;
      }();
      const bool u_set = doubt && !sure_edge;
      paint[size_t(y) * size_t(width) + size_t(x)] = edge;
      unsure[size_t(y) * size_t(width) + size_t(x)] = u_set;
    }
  }
  return paint;
}

}  // namespace reference
