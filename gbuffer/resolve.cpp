#include "gbuffer/resolve.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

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


// One row segment of every plane, resolved here in cache, then streamed to
// the G-buffer with non-temporal stores: the 88 bytes per pixel are written
// once without first being read for ownership, which halves the memory
// traffic of the pass's largest stream.
constexpr int kSegment = 64;
constexpr int kPlaneCount = 23;  // view depth, position, normal, ka, kd, ks, ke, shininess, gouraud
struct alignas(64) Stage {
  float v[kPlaneCount][kSegment];
};

void streamRow(float* dst, const float* src, int n) {
#if defined(__SSE2__)
  int i = 0;
  for (; i < n && (reinterpret_cast<uintptr_t>(dst + i) & 15) != 0; ++i) dst[i] = src[i];
  for (; i + 4 <= n; i += 4) _mm_stream_ps(dst + i, _mm_loadu_ps(src + i));
  for (; i < n; ++i) dst[i] = src[i];
#else
  std::memcpy(dst, src, size_t(n) * sizeof(float));
#endif
}

// The G-buffer's planes as raw pointers: stores through them cannot alias the
// GBuffer object, so the compiler need not reload every plane's address after
// every store (it had to through Plane::operator[]).
struct PlanePointers {
  float *view_depth, *px, *py, *pz, *nx, *ny, *nz;
  float *ka[3], *kd[3], *ks[3], *ke[3];
  float *shininess;
  float *gouraud[3];  // null without Gouraud
  explicit PlanePointers(GBuffer& gb)
      : view_depth(gb.view_depth.data()), px(gb.position.x.data()), py(gb.position.y.data()),
        pz(gb.position.z.data()), nx(gb.normal.x.data()), ny(gb.normal.y.data()),
        nz(gb.normal.z.data()),
        ka{gb.ka.x.data(), gb.ka.y.data(), gb.ka.z.data()},
        kd{gb.kd.x.data(), gb.kd.y.data(), gb.kd.z.data()},
        ks{gb.ks.x.data(), gb.ks.y.data(), gb.ks.z.data()},
        ke{gb.ke.x.data(), gb.ke.y.data(), gb.ke.z.data()},
        shininess(gb.shininess.data()),
        gouraud{gb.gouraud.x.data(), gb.gouraud.y.data(), gb.gouraud.z.data()} {}
  explicit PlanePointers(Stage& s)
      : view_depth(s.v[0]), px(s.v[1]), py(s.v[2]), pz(s.v[3]), nx(s.v[4]), ny(s.v[5]),
        nz(s.v[6]), ka{s.v[7], s.v[8], s.v[9]}, kd{s.v[10], s.v[11], s.v[12]},
        ks{s.v[13], s.v[14], s.v[15]}, ke{s.v[16], s.v[17], s.v[18]}, shininess(s.v[19]),
        gouraud{s.v[20], s.v[21], s.v[22]} {}
  float* plane(int i) const {  // in Stage order
    float* const all[kPlaneCount] = {view_depth, px, py, pz, nx, ny, nz, ka[0], ka[1], ka[2],
                                     kd[0], kd[1], kd[2], ks[0], ks[1], ks[2], ke[0], ke[1],
                                     ke[2], shininess, gouraud[0], gouraud[1], gouraud[2]};
    return all[i];
  }
};

inline void put3(float* const planes[3], size_t p, const Vec3& v) {
  planes[0][p] = v.x;
  planes[1][p] = v.y;
  planes[2][p] = v.z;
}

}  // namespace

void resolveTile(const FrameGeometry& g, const FrameCamera& camera, const TileRect& rect,
                 GBuffer& gb) {
  const bool gouraud = !gb.gouraud.x.empty();
  const bool perspective = camera.camera.projection == ProjectionType::Perspective;
  const PlanePointers planes(gb);
  Stage stage;
  const PlanePointers out(stage);
  const int plane_count = gouraud ? kPlaneCount : kPlaneCount - 3;
  const uint32_t* const visibility = gb.visibility.data();
  PrimitiveResolve cache[kPrimitiveCacheSize];
  const DVec3 eye(camera.eye), f(camera.forward), r(camera.right), u(camera.up);
  const Vec3 zero(0.0f);
  for (int y = rect.y0; y < rect.y1; ++y) {
    // primaryRay's screen-to-view mapping, split into its row and column parts.
    const double ndc_y = 1.0 - 2.0 * (y + 0.5) / camera.height;
    const double b = ndc_y * camera.half_height;
    const DVec3 row_dir = f + b * u;        // perspective: d = row_dir + a r
    const DVec3 row_origin = eye + b * u;   // orthographic: o = row_origin + a r
    for (int x0 = rect.x0; x0 < rect.x1; x0 += kSegment) {
      const int x1 = std::min(rect.x1, x0 + kSegment);
      for (int x = x0; x < x1; ++x) {
        const uint32_t vis = visibility[gb.index(x, y)];
        const size_t p = size_t(x - x0);  // in the stage
        if (!isCovered(vis)) {  // the empty values, as GBuffer::allocate leaves them
          out.view_depth[p] = kInfinity;
          out.px[p] = out.py[p] = out.pz[p] = 0.0f;
          out.nx[p] = out.ny[p] = out.nz[p] = 0.0f;
          put3(out.ka, p, zero);
          put3(out.kd, p, zero);
          put3(out.ks, p, zero);
          put3(out.ke, p, zero);
          out.shininess[p] = 0.0f;
          if (gouraud) put3(out.gouraud, p, zero);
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

        out.px[p] = pos.x;
        out.py[p] = pos.y;
        out.pz[p] = pos.z;
        out.nx[p] = n.x;
        out.ny[p] = n.y;
        out.nz[p] = n.z;
        out.view_depth[p] = camera.viewDepth(pos);
        const Material& m = *pr.material;
        put3(out.ka, p, m.ambient);
        put3(out.kd, p, m.diffuse);
        put3(out.ks, p, m.specular);
        put3(out.ke, p, m.emission);
        out.shininess[p] = m.shininess;
        if (gouraud) {
          put3(out.gouraud, p,
               float(bary.x) * pr.c0 + float(bary.y) * pr.c1 + float(bary.z) * pr.c2);
        }
      }
      const size_t row = gb.index(x0, y);
      for (int i = 0; i < plane_count; ++i) streamRow(planes.plane(i) + row, stage.v[i], x1 - x0);
    }
  }
#if defined(__SSE2__)
  _mm_sfence();  // the streamed stores are visible before the task completes
#endif
}

}  // namespace tessera::raster
