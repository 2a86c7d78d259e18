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

namespace {

// What the resolve needs of one primitive, computed once per tile run and
// kept in a small cache: many pixels in a row (and in the next row) share it.
//
// Moller-Trumbore's barycentrics for a ray o + t d and triangle p0 p1 p2
// (e1 = p1 - p0, e2 = p2 - p0, tv = o - p0) are
//   det = e1 . (d x e2) = d . (e2 x e1)
//   b1  = tv . (d x e2) / det = d . (e2 x tv) / det
//   b2  = d . (tv x e1) / det,
// by the cyclic symmetry of the triple product. For a perspective camera o is
// the eye for every pixel, so e2 x e1, e2 x tv and tv x e1 are per-primitive
// constants and each pixel costs three dot products and a division (d need
// not be unit: the ratios do not depend on its length). For an orthographic
// camera d is the constant forward vector and o moves: det, d x e2 and
// e1 x d are the constants, and b1 = tv . (d x e2) / det, b2 = tv . (e1 x d) / det.
struct PrimitiveResolve {
  uint32_t visibility = kNoPrimitive;
  bool solvable = false;     // det != 0 and finite (for orthographic, the constant det)
  DVec3 p0, p1, p2;
  DVec3 det_v, b1_v, b2_v;   // perspective: dot with d; orthographic: dot with tv
  double inv_det = 0.0;      // orthographic only
  Vec3 n0, n1, n2;           // vertex normals
  Vec3 face_normal;          // the fallback where the vertex normals cancel
  const Material* material = nullptr;
  Vec3 c0{0.0f}, c1{0.0f}, c2{0.0f};  // Gouraud colours of the drawn side
};

void preparePrimitive(const FrameGeometry& g, const FrameCamera& camera, bool perspective,
                      bool gouraud, uint32_t vis, PrimitiveResolve& r) {
  r.visibility = vis;
  const uint32_t prim = primitiveOf(vis);
  const uint32_t* idx = &g.vertices[3 * size_t(prim)];
  r.p0 = DVec3(g.world_position[idx[0]]);
  r.p1 = DVec3(g.world_position[idx[1]]);
  r.p2 = DVec3(g.world_position[idx[2]]);
  const DVec3 e1 = r.p1 - r.p0, e2 = r.p2 - r.p0;
  if (perspective) {
    const DVec3 tv = DVec3(camera.eye) - r.p0;
    r.det_v = glm::cross(e2, e1);
    r.b1_v = glm::cross(e2, tv);
    r.b2_v = glm::cross(tv, e1);
    r.solvable = true;  // per pixel
  } else {
    const DVec3 d(camera.forward);
    const DVec3 pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    r.solvable = det != 0.0 && std::isfinite(det);
    r.inv_det = r.solvable ? 1.0 / det : 0.0;
    r.b1_v = pv;
    r.b2_v = glm::cross(e1, d);
  }
  r.n0 = g.world_normal[idx[0]];
  r.n1 = g.world_normal[idx[1]];
  r.n2 = g.world_normal[idx[2]];
  r.face_normal = Vec3(glm::normalize(glm::cross(r.p1 - r.p0, r.p2 - r.p0)));
  r.material = &g.materials[g.material[prim]];
  if (gouraud) {
    const std::vector<Vec3>& c = isBackFace(vis) ? g.vertex_colour_back : g.vertex_colour_front;
    r.c0 = c[idx[0]];
    r.c1 = c[idx[1]];
    r.c2 = c[idx[2]];
  }
}

// Clamps (b0, b1, b2) to the triangle as rayTriangleBarycentrics does.
bool clampBarycentrics(double b1, double b2, DVec3& bary) {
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

constexpr size_t kPrimitiveCacheSize = 64;  // a tile row's worth of tiny triangles

}  // namespace

void resolveTile(const FrameGeometry& g, const FrameCamera& camera, const TileRect& rect,
                 GBuffer& gb) {
  const bool gouraud = !gb.gouraud.x.empty();
  const bool perspective = camera.camera.projection == ProjectionType::Perspective;
  PrimitiveResolve cache[kPrimitiveCacheSize];
  const DVec3 eye(camera.eye), f(camera.forward), r(camera.right), u(camera.up);
  for (int y = rect.y0; y < rect.y1; ++y) {
    // primaryRay's screen-to-view mapping, split into its row and column parts.
    const double ndc_y = 1.0 - 2.0 * (y + 0.5) / camera.height;
    const double b = ndc_y * camera.half_height;
    const DVec3 row_dir = f + b * u;        // perspective: d = row_dir + a r
    const DVec3 row_origin = eye + b * u;   // orthographic: o = row_origin + a r
    for (int x = rect.x0; x < rect.x1; ++x) {
      const size_t p = gb.index(x, y);
      const uint32_t vis = gb.visibility[p];
      if (!isCovered(vis)) {  // the empty values, as GBuffer::allocate leaves them
        gb.view_depth[p] = kInfinity;
        gb.position.set(p, Vec3(0.0f));
        gb.normal.set(p, Vec3(0.0f));
        gb.ka.set(p, Vec3(0.0f));
        gb.kd.set(p, Vec3(0.0f));
        gb.ks.set(p, Vec3(0.0f));
        gb.ke.set(p, Vec3(0.0f));
        gb.shininess[p] = 0.0f;
        if (gouraud) gb.gouraud.set(p, Vec3(0.0f));
        continue;
      }
      PrimitiveResolve& pr = cache[primitiveOf(vis) % kPrimitiveCacheSize];
      if (pr.visibility != vis) preparePrimitive(g, camera, perspective, gouraud, vis, pr);

      const double ndc_x = 2.0 * (x + 0.5) / camera.width - 1.0;
      const double a = ndc_x * camera.half_width;
      DVec3 bary(1.0 / 3.0);
      if (perspective) {
        const DVec3 d = row_dir + a * r;
        const double det = glm::dot(d, pr.det_v);
        if (det != 0.0 && std::isfinite(det)) {
          const double inv = 1.0 / det;
          clampBarycentrics(glm::dot(d, pr.b1_v) * inv, glm::dot(d, pr.b2_v) * inv, bary);
        }
      } else if (pr.solvable) {
        const DVec3 tv = row_origin + a * r - pr.p0;
        clampBarycentrics(glm::dot(tv, pr.b1_v) * pr.inv_det, glm::dot(tv, pr.b2_v) * pr.inv_det,
                          bary);
      }

      const Vec3 pos = Vec3(bary.x * pr.p0 + bary.y * pr.p1 + bary.z * pr.p2);
      Vec3 n = float(bary.x) * pr.n0 + float(bary.y) * pr.n1 + float(bary.z) * pr.n2;
      const float len = glm::length(n);
      if (len > 0.0f && std::isfinite(len)) {
        n /= len;
      } else {  // opposite vertex normals cancel: fall back to the face normal
        n = pr.face_normal;
      }
      if (isBackFace(vis)) n = -n;  // two-sided lighting: face the viewer

      gb.position.set(p, pos);
      gb.normal.set(p, n);
      gb.view_depth[p] = camera.viewDepth(pos);
      const Material& m = *pr.material;
      gb.ka.set(p, m.ambient);
      gb.kd.set(p, m.diffuse);
      gb.ks.set(p, m.specular);
      gb.ke.set(p, m.emission);
      gb.shininess[p] = m.shininess;
      if (gouraud) {
        gb.gouraud.set(p, float(bary.x) * pr.c0 + float(bary.y) * pr.c1 + float(bary.z) * pr.c2);
      }
    }
  }
}

}  // namespace tessera::raster
