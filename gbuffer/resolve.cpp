#include "gbuffer/resolve.h"

#include <algorithm>
#include <cmath>

namespace tessera::raster {

bool rayTriangleBarycentrics(const Ray& ray, const DVec3& p0, const DVec3& p1, const DVec3& p2,
                             DVec3& bary) {
  // Moller-Trumbore without the inside test.
  const DVec3 e1 = p1 - p0, e2 = p2 - p0;
  const DVec3 pv = glm::cross(ray.direction, e2);
  const double det = glm::dot(e1, pv);
  if (det == 0.0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const DVec3 tv = ray.origin - p0;
  double b1 = glm::dot(tv, pv) * inv;
  const DVec3 qv = glm::cross(tv, e1);
  double b2 = glm::dot(ray.direction, qv) * inv;
  double b0 = 1.0 - b1 - b2;
  if (b0 < 0.0 || b1 < 0.0 || b2 < 0.0) {
    b0 = std::max(b0, 0.0);
    b1 = std::max(b1, 0.0);
    b2 = std::max(b2, 0.0);
    const double sum = b0 + b1 + b2;
    if (!(sum > 0.0)) return false;
    b0 /= sum;
    b1 /= sum;
    b2 /= sum;
  }
  bary = DVec3(b0, b1, b2);
  return true;
}

void resolveTile(const FrameGeometry& g, const FrameCamera& camera, const TileRect& rect,
                 GBuffer& gb) {
  const bool gouraud = !gb.gouraud.x.empty();
  for (int y = rect.y0; y < rect.y1; ++y) {
    for (int x = rect.x0; x < rect.x1; ++x) {
      const size_t p = gb.index(x, y);
      const uint32_t vis = gb.visibility[p];
      if (!isCovered(vis)) continue;
      const uint32_t prim = primitiveOf(vis);
      const uint32_t* idx = &g.vertices[3 * size_t(prim)];
      const DVec3 p0(g.world_position[idx[0]]), p1(g.world_position[idx[1]]),
          p2(g.world_position[idx[2]]);
      DVec3 b(1.0 / 3.0);
      rayTriangleBarycentrics(camera.primaryRay(x + 0.5, y + 0.5), p0, p1, p2, b);

      const Vec3 pos = Vec3(b.x * p0 + b.y * p1 + b.z * p2);
      Vec3 n = float(b.x) * g.world_normal[idx[0]] + float(b.y) * g.world_normal[idx[1]] +
               float(b.z) * g.world_normal[idx[2]];
      const float len = glm::length(n);
      if (len > 0.0f && std::isfinite(len)) {
        n /= len;
      } else {  // opposite vertex normals cancel: fall back to the face normal
        n = Vec3(glm::normalize(glm::cross(p1 - p0, p2 - p0)));
      }
      if (isBackFace(vis)) n = -n;  // two-sided lighting: face the viewer

      gb.position.set(p, pos);
      gb.normal.set(p, n);
      gb.view_depth[p] = camera.viewDepth(pos);
      const Material& m = g.materials[g.material[prim]];
      gb.ka.set(p, m.ambient);
      gb.kd.set(p, m.diffuse);
      gb.ks.set(p, m.specular);
      gb.ke.set(p, m.emission);
      gb.shininess[p] = m.shininess;
      if (gouraud) {
        const std::vector<Vec3>& c =
            isBackFace(vis) ? g.vertex_colour_back : g.vertex_colour_front;
        gb.gouraud.set(p, float(b.x) * c[idx[0]] + float(b.y) * c[idx[1]] +
                              float(b.z) * c[idx[2]]);
      }
    }
  }
}

}  // namespace tessera::raster
