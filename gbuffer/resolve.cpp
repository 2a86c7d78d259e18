#include "gbuffer/resolve.h"

#include <algorithm>
#include <cmath>
#include <climits>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <memory>
#include <vector>

#include "core/cpu_features.h"
#include "core/isa.h"
#include "core/large_array.h"
#include "gbuffer/primitive_table.h"
#include "gbuffer/resolve_kernel.h"
#include "gbuffer/surface_coefficients.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace tessera::raster {
namespace {

// (b0, b1, b2) = (1 - b1 - b2, b1, b2), clamped to the triangle when the
// sample lies a little outside it (snapping moves samples by up to half a
// subpixel); false when nothing is left of it (bary is then untouched).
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

}  // namespace

bool rayTriangleBarycentrics(const Ray& ray, const DVec3& p0, const DVec3& p1, const DVec3& p2,
                             DVec3& bary) {
  // Moller-Trumbore without the inside test.
  const DVec3 e1 = p1 - p0, e2 = p2 - p0;
  const DVec3 pv = glm::cross(ray.direction, e2);
  const double det = glm::dot(e1, pv);
  if (det == 0.0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const DVec3 tv = ray.origin - p0;
  const DVec3 qv = glm::cross(tv, e1);
  return clampBarycentrics(glm::dot(tv, pv) * inv, glm::dot(ray.direction, qv) * inv, bary);
}

namespace {

void prepareEntry(const FrameGeometry& g, const FrameCamera& camera, bool perspective,
                  bool gouraud, uint32_t vis, PrimitiveResolve& r);

bool slotSimd(const TextureSlot& s) { return !s.texture || (s.simd && s.texcoord < 2); }

}  // namespace

void preparePrimitive(const FrameGeometry& g, const FrameCamera& camera, bool perspective,
                      bool gouraud, uint32_t vis, PrimitiveResolve& r) {
  prepareEntry(g, camera, perspective, gouraud, vis, r);
  const MaterialTextures& t = *r.textures;
  r.simd_textured = t.textured && !r.colored && (!t.normal.texture || r.has_tangents) &&
                    slotSimd(t.base_color) && slotSimd(t.metallic_roughness) &&
                    slotSimd(t.emissive) && slotSimd(t.normal);
}

namespace {

void prepareEntry(const FrameGeometry& g, const FrameCamera& camera, bool perspective,
                  bool gouraud, uint32_t vis, PrimitiveResolve& r) {
  // Runs about once per visible triangle per tile: only what every pixel
  // needs is computed here; the texture and vertex-colour inputs only for
  // primitives that use them, the face normal only where a pixel needs it.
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
  const uint32_t mat = g.material[prim];
  r.material = &g.materials[mat];
  r.material_index = mat;
  r.textures = &g.material_textures[mat];
  const Material& m = *r.material;
  const Vec3* const coefficient_sets[4] = {&m.ambient, &m.diffuse, &m.specular, &m.emission};
  for (int k = 0; k < 4; ++k) {
    r.coefficients[3 * k] = coefficient_sets[k]->x;
    r.coefficients[3 * k + 1] = coefficient_sets[k]->y;
    r.coefficients[3 * k + 2] = coefficient_sets[k]->z;
  }
  r.coefficients[12] = m.shininess;
  r.colored = false;
  if (!g.color.empty()) {
    for (int k = 0; k < 3; ++k) {
      r.color[k] = g.color[idx[k]];
      r.colored = r.colored || r.color[k] != Vec4(1.0f);
    }
  }
  r.shaded = r.textures->textured || r.colored;
  if (gouraud) {
    const std::vector<Vec3>& c = isBackFace(vis) ? g.vertex_colour_back : g.vertex_colour_front;
    r.c0 = c[idx[0]];
    r.c1 = c[idx[1]];
    r.c2 = c[idx[2]];
  }
  r.has_tangents = false;
  if (!r.textures->textured) return;
  if (!g.texcoord0.empty()) {
    for (int k = 0; k < 3; ++k) {
      r.uv[0][k] = g.texcoord0[idx[k]];
      r.uv[1][k] = g.texcoord1[idx[k]];
    }
  }
  if (!r.textures->normal.texture) return;
  r.has_tangents = !g.world_tangent.empty();
  if (r.has_tangents) {
    for (int k = 0; k < 3; ++k) r.tangent[k] = g.world_tangent[idx[k]];
    return;
  }
  // A scene built in code without tangents: the triangle's own dP/du, with
  // glTF's handedness (see core/texture_tangents.cpp).
  const uint8_t set = r.textures->normal.texcoord;
  const Vec3 e1f = Vec3(e1), e2f = Vec3(e2);
  const Vec2 d1 = r.uv[set][1] - r.uv[set][0], d2 = r.uv[set][2] - r.uv[set][0];
  const float det = d1.x * d2.y - d2.x * d1.y;
  Vec4 t(1.0f, 0.0f, 0.0f, 1.0f);
  if (std::fabs(det) > 0.0f && std::isfinite(det)) {
    const Vec3 tu = (e1f * d2.y - e2f * d1.y) / det;
    const Vec3 tv = (e2f * d1.x - e1f * d2.x) / det;
    const Vec3 fn = glm::cross(e1f, e2f);
    const float len = glm::length(tu);
    if (len > 0.0f && std::isfinite(len))
      t = Vec4(tu / len, glm::dot(glm::cross(fn, tu), tv) > 0.0f ? -1.0f : 1.0f);
  }
  r.tangent[0] = r.tangent[1] = r.tangent[2] = t;
  r.has_tangents = true;
}

}  // namespace

Vec3 PrimitiveResolve::faceNormal() const {
  return Vec3(glm::normalize(glm::cross(p1 - p0, p2 - p0)));
}

namespace {


// The image plane a pixel's ray goes through: pixel (x, y) is the point
// (a, b) = ((2 (x + 1/2) / width - 1) hw, (1 - 2 (y + 1/2) / height) hh),
// and one pixel step moves it by (da, db).
struct ImagePlane {
  DVec3 eye, f, r, u;
  double da, db;
  bool perspective;
  explicit ImagePlane(const FrameCamera& c)
      : eye(c.eye), f(c.forward), r(c.right), u(c.up), da(2.0 * c.half_width / c.width),
        db(-2.0 * c.half_height / c.height),
        perspective(c.camera.projection == ProjectionType::Perspective) {}
  double a(const FrameCamera& c, int x) const { return (2.0 * (x + 0.5) / c.width - 1.0) * c.half_width; }
  double b(const FrameCamera& c, int y) const { return (1.0 - 2.0 * (y + 0.5) / c.height) * c.half_height; }
};

// (b1, b2) of the ray through (a, b), not clamped: the plane's affine
// coordinates, so neighbouring samples give exact derivatives.
inline bool planeBarycentrics(const PrimitiveResolve& pr, const ImagePlane& ip, double a, double b,
                              double& b1, double& b2) {
  if (ip.perspective) {
    const DVec3 d = ip.f + b * ip.u + a * ip.r;
    const double det = glm::dot(d, pr.det_v);
    if (det == 0.0 || !std::isfinite(det)) return false;
    const double inv = 1.0 / det;
    b1 = glm::dot(d, pr.b1_v) * inv;
    b2 = glm::dot(d, pr.b2_v) * inv;
    return true;
  }
  if (!pr.solvable) return false;
  const DVec3 tv = ip.eye + b * ip.u + a * ip.r - pr.p0;
  b1 = glm::dot(tv, pr.b1_v) * pr.inv_det;
  b2 = glm::dot(tv, pr.b2_v) * pr.inv_det;
  return true;
}

// Both texcoord sets at the sample (bary, clamped as the resolve uses it) and
// their derivatives per pixel from the unclamped plane coordinates at the
// sample and at (a + da, b) and (a, b + db). A neighbour whose ray misses the
// plane (edge-on) gives zero derivatives: level 0.
void uvFootprint(const PrimitiveResolve& pr, const ImagePlane& ip, double a, double b,
                 const DVec3& bary, UvFootprint& fp) {
  double b1 = 0, b2 = 0, b1x = 0, b2x = 0, b1y = 0, b2y = 0;
  const bool ok = planeBarycentrics(pr, ip, a, b, b1, b2);
  const bool okx = ok && planeBarycentrics(pr, ip, a + ip.da, b, b1x, b2x);
  const bool oky = ok && planeBarycentrics(pr, ip, a, b + ip.db, b1y, b2y);
  const float w0 = float(bary.x), w1 = float(bary.y), w2 = float(bary.z);
  for (int s = 0; s < 2; ++s) {
    const Vec2* uv = pr.uv[s];
    fp.uv[s] = w0 * uv[0] + w1 * uv[1] + w2 * uv[2];
    const Vec2 e1 = uv[1] - uv[0], e2 = uv[2] - uv[0];
    fp.dx[s] = okx ? float(b1x - b1) * e1 + float(b2x - b2) * e2 : Vec2(0.0f);
    fp.dy[s] = oky ? float(b1y - b1) * e1 + float(b2y - b2) * e2 : Vec2(0.0f);
    if (!std::isfinite(fp.dx[s].x + fp.dx[s].y + fp.dy[s].x + fp.dy[s].y))
      fp.dx[s] = fp.dy[s] = Vec2(0.0f);
  }
}

inline Vec4 sampleAt(const TextureSlot& t, const UvFootprint& fp) {
  return sampleSlot(t, fp.uv[t.texcoord], fp.dx[t.texcoord], fp.dy[t.texcoord]);
}

inline Vec4 vertexColor(const PrimitiveResolve& pr, const DVec3& bary) {
  return float(bary.x) * pr.color[0] + float(bary.y) * pr.color[1] + float(bary.z) * pr.color[2];
}

// The per-pixel material of a textured or vertex-coloured primitive
// (gbuffer/surface_coefficients.h's mapping at the pixel's footprint), and
// the normal map (tangent space, xy x scale).
// n is the interpolated unit normal on the triangle's front side.
struct Surface {
  Vec3 ka, kd, ks, ke;
  float shininess;
};
void texturedSurface(const PrimitiveResolve& pr, const UvFootprint& fp, const DVec3& bary, Vec3& n,
                     Surface& out) {
  const Material& m = *pr.material;
  const MaterialTextures& t = *pr.textures;
  const SurfaceCoefficients c =
      mappedCoefficients(m, t, pr.colored ? vertexColor(pr, bary) : Vec4(1.0f), pr.colored,
                         [&](const TextureSlot& slot) { return sampleAt(slot, fp); });
  out.ka = c.ka;
  out.kd = c.kd;
  out.ks = c.ks;
  out.ke = c.ke;
  out.shininess = c.shininess;

  if (t.normal.texture && pr.has_tangents) {
    const Vec4 texel = sampleAt(t.normal, fp);
    Vec3 tn = Vec3(texel) * 2.0f - 1.0f;
    tn.x *= m.normal_scale;
    tn.y *= m.normal_scale;
    const Vec4 tw = float(bary.x) * pr.tangent[0] + float(bary.y) * pr.tangent[1] +
                    float(bary.z) * pr.tangent[2];
    Vec3 tangent = Vec3(tw) - n * glm::dot(n, Vec3(tw));  // Gram-Schmidt against n
    const float len = glm::length(tangent);
    if (len > 1e-12f && std::isfinite(len)) {
      tangent /= len;
      const Vec3 bitangent = glm::cross(n, tangent) * (tw.w < 0.0f ? -1.0f : 1.0f);
      const Vec3 perturbed = tangent * tn.x + bitangent * tn.y + n * tn.z;
      const float plen = glm::length(perturbed);
      if (plen > 0.0f && std::isfinite(plen)) n = perturbed / plen;
    }
  }
}

// The primitives a tile's pixels show (gbuffer/primitive_table.h), each
// prepared once, and for every pixel of the tile the index of its
// primitive's entry.
class TilePrimitives {
 public:
  // Scans rect's visibility, numbers its distinct primitives in first-seen
  // order and prepares them (the preparations are independent, so their
  // cache misses on the vertex arrays overlap, and are prefetched). With
  // simd, the rows are scanned by the AVX-512 scan (the same numbers).
  void prepare(const FrameGeometry& g, const FrameCamera& camera, bool perspective, bool gouraud,
               const uint32_t* visibility, size_t stride, const TileRect& rect, bool simd) {
    const int w = rect.x1 - rect.x0, h = rect.y1 - rect.y0;
    const size_t pixels = size_t(w) * size_t(h);
    if (entries_.capacity() == 0) entries_.reserve(kInitialEntries);
    if (index_.size() < pixels) index_.resize(pixels);
    table_.begin();
    for (int y = 0; y < h; ++y) {
      const uint32_t* const row = visibility + size_t(rect.y0 + y) * stride + size_t(rect.x0);
      int32_t* const out = index_.data() + size_t(y) * size_t(w);
#if TESSERA_HAVE_AVX512
      if (simd) {
        indexRowAvx512(row, w, table_, out);
        continue;
      }
#endif
      indexRow(row, w, table_, out);
    }
    const std::vector<uint32_t>& order = table_.order();
    const size_t n = order.size();
    if (entries_.size() < n) entries_.resize(n);
    const uint32_t* const vertices = g.vertices.data();
    constexpr size_t kIndexAhead = 16, kVertexAhead = 8;
    for (size_t k = 0; k < n; ++k) {
      if (k + kIndexAhead < n)
        __builtin_prefetch(vertices + 3 * size_t(primitiveOf(order[k + kIndexAhead])));
      if (k + kVertexAhead < n) {
        const uint32_t* idx = vertices + 3 * size_t(primitiveOf(order[k + kVertexAhead]));
        for (int v = 0; v < 3; ++v) {
          __builtin_prefetch(&g.world_position[idx[v]]);
          __builtin_prefetch(&g.world_normal[idx[v]]);
        }
      }
      preparePrimitive(g, camera, perspective, gouraud, order[k], entries_[k]);
    }
    width_ = w;
    x0_ = rect.x0;
    y0_ = rect.y0;
  }
  // The entry indices of row y from column x of the prepared tile; -1
  // where uncovered.
  const int32_t* index(int x, int y) const {
    return index_.data() + size_t(y - y0_) * size_t(width_) + size_t(x - x0_);
  }
  const PrimitiveResolve& entry(int32_t i) const { return entries_[size_t(i)]; }
  const PrimitiveResolve* entries() const { return entries_.data(); }

  static TilePrimitives& forThisThread() {
    thread_local TilePrimitives primitives;
    return primitives;
  }

 private:
  // LargeArrays (core/large_array.h): huge-page memory. A std::vector's
  // ~430-byte entries, grown tile after tile, came from malloc's 4 KiB
  // pages: ~250 page faults per frame on two threads (12-15 us each here).
  static constexpr size_t kInitialEntries = 1024;
  PrimitiveTable table_;
  LargeArray<PrimitiveResolve> entries_{large::Accounting::Scratch};
  LargeArray<int32_t> index_{large::Accounting::Scratch};  // per pixel of the tile, row-major
  int width_ = 0, x0_ = 0, y0_ = 0;
};


// One row segment of every plane, resolved here in cache, then streamed to
// the G-buffer with non-temporal stores: the 40 (92) bytes per pixel are
// written once without first being read for ownership, which halves the
// memory traffic of the pass's largest stream.
constexpr int kSegment = kResolveSegment;
// view depth, position, normal, ka, kd, ks, ke, shininess, gouraud, material
constexpr int kPlaneCount = 24;
constexpr int kCoefficientPlane = 7;  // ka.x; then the 12 others of the 13
constexpr int kGouraudPlane = 20;
constexpr int kMaterialPlane = 23;  // the uint32 index's bits
struct alignas(64) Stage {
  float v[kPlaneCount][kSegment];
};

// The head and tail that are not whole aligned vectors, with plain stores.
inline int alignedStart(const float* dst, int n, int bytes) {
  int i = 0;
  while (i < n && (reinterpret_cast<uintptr_t>(dst + i) & uintptr_t(bytes - 1)) != 0) ++i;
  return i;
}

// A plane's element as bits (the material plane holds uint32 values).
inline void copyElement(float* dst, const float* src) { std::memcpy(dst, src, sizeof(float)); }

void streamRow(float* dst, const float* src, int n) {
#if defined(__SSE2__)
  int i = alignedStart(dst, n, 16);
  for (int k = 0; k < i; ++k) copyElement(dst + k, src + k);
  for (; i + 4 <= n; i += 4) _mm_stream_ps(dst + i, _mm_loadu_ps(src + i));
  for (; i < n; ++i) copyElement(dst + i, src + i);
#else
  std::memcpy(dst, src, size_t(n) * sizeof(float));
#endif
}

#if defined(__x86_64__) && defined(__GNUC__)
// One instruction per 64-byte line where the CPU has AVX-512 (a whole line
// per store is what write combining wants, and a quarter of the
// instructions of the SSE loop, which was the resolve's largest single cost
// in instruction counts).
__attribute__((target("avx512f"))) void streamRowAvx512(float* dst, const float* src, int n) {
  int i = alignedStart(dst, n, 64);
  for (int k = 0; k < i; ++k) copyElement(dst + k, src + k);
  for (; i + 16 <= n; i += 16) _mm512_stream_ps(dst + i, _mm512_loadu_ps(src + i));
  for (; i < n; ++i) copyElement(dst + i, src + i);
}
#endif

// The planes a tile's resolve streams out: G-buffer rows dst[k] from stage
// rows src[k]; the first `full` of them (those whose empty value is not
// zero: view depth, material) at every pixel, the others, with planes_zero,
// only where a line shows a primitive.
struct StreamedPlanes {
  float* dst[kPlaneCount];
  const float* src[kPlaneCount];
  int count = 0, full = 0;
  void add(float* d, const float* s) {
    dst[count] = d;
    src[count++] = s;
  }
};

// Copies planes [first, last) of p, pixels [x, x + n) of the segment, to
// their G-buffer rows from `row` on.
void streamRows(const StreamedPlanes& p, int first, int last, size_t row, int x, int n) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool avx512 = cpuHasAvx512f();
  if (avx512) {
    for (int k = first; k < last; ++k) streamRowAvx512(p.dst[k] + row, p.src[k] + x, n);
    return;
  }
#endif
  for (int k = first; k < last; ++k) streamRow(p.dst[k] + row, p.src[k] + x, n);
}

// Copies the zero-empty planes only over the 64-byte lines of the G-buffer
// that show a primitive (bit i of covered: pixel i), the full ones over all
// n: for planes whose other lines hold their empty value, zero, already.
// Every plane has the same alignment (each starts on a cache line), so the
// lines fall alike in all of them.
void streamCoveredLines(const StreamedPlanes& p, size_t row, int n, uint64_t covered) {
  streamRows(p, 0, p.full, row, 0, n);
  if (p.full == p.count) return;
  constexpr int kLine = 16;  // floats per 64-byte line
  const int head = int((reinterpret_cast<uintptr_t>(p.dst[p.full] + row) & 63) / sizeof(float));
  int run = -1;  // the first pixel of the run of lines to stream, or -1
  for (int s = 0; s < n;) {
    const int e = std::min(n, s == 0 && head != 0 ? kLine - head : s + kLine);
    const bool shows = ((covered >> s) & ((uint64_t(1) << (e - s)) - 1)) != 0;
    if (shows && run < 0) run = s;
    if (!shows && run >= 0) {
      streamRows(p, p.full, p.count, row + size_t(run), run, s - run);
      run = -1;
    }
    s = e;
  }
  if (run >= 0) streamRows(p, p.full, p.count, row + size_t(run), run, n - run);
}

// The G-buffer's planes as raw pointers: stores through them cannot alias the
// GBuffer object, so the compiler need not reload every plane's address after
// every store (it had to through Plane::operator[]).
struct PlanePointers {
  float *view_depth, *px, *py, *pz, *nx, *ny, *nz;
  float *ka[3], *kd[3], *ks[3], *ke[3];  // null without per-pixel coefficients
  float *shininess;
  float *gouraud[3];  // null without Gouraud
  float* material;    // the uint32 plane, written as bits
  explicit PlanePointers(GBuffer& gb)
      : view_depth(gb.view_depth.data()), px(gb.position.x.data()), py(gb.position.y.data()),
        pz(gb.position.z.data()), nx(gb.normal.x.data()), ny(gb.normal.y.data()),
        nz(gb.normal.z.data()),
        ka{gb.ka.x.data(), gb.ka.y.data(), gb.ka.z.data()},
        kd{gb.kd.x.data(), gb.kd.y.data(), gb.kd.z.data()},
        ks{gb.ks.x.data(), gb.ks.y.data(), gb.ks.z.data()},
        ke{gb.ke.x.data(), gb.ke.y.data(), gb.ke.z.data()},
        shininess(gb.shininess.data()),
        gouraud{gb.gouraud.x.data(), gb.gouraud.y.data(), gb.gouraud.z.data()},
        material(reinterpret_cast<float*>(gb.material.data())) {}
  explicit PlanePointers(Stage& s)
      : view_depth(s.v[0]), px(s.v[1]), py(s.v[2]), pz(s.v[3]), nx(s.v[4]), ny(s.v[5]),
        nz(s.v[6]), ka{s.v[7], s.v[8], s.v[9]}, kd{s.v[10], s.v[11], s.v[12]},
        ks{s.v[13], s.v[14], s.v[15]}, ke{s.v[16], s.v[17], s.v[18]}, shininess(s.v[19]),
        gouraud{s.v[20], s.v[21], s.v[22]}, material(s.v[kMaterialPlane]) {}
  float* plane(int i) const {  // in Stage order
    float* const all[kPlaneCount] = {view_depth, px, py, pz, nx, ny, nz, ka[0], ka[1], ka[2],
                                     kd[0], kd[1], kd[2], ks[0], ks[1], ks[2], ke[0], ke[1],
                                     ke[2], shininess, gouraud[0], gouraud[1], gouraud[2],
                                     material};
    return all[i];
  }
};

inline void put3(float* const planes[3], size_t p, const Vec3& v) {
  planes[0][p] = v.x;
  planes[1][p] = v.y;
  planes[2][p] = v.z;
}

// One pixel of resolveTile, the scalar path: every case (textures, vertex
// colours, Gouraud colours, orthographic cameras, the face-normal
// fallback). The SIMD kernel does the common case and leaves the rest here.
struct PixelResolver {
  const FrameGeometry& g;
  const FrameCamera& camera;
  const TilePrimitives& primitives;
  const ImagePlane& image_plane;
  DVec3 r;
  bool perspective, gouraud;
  const PlanePointers& out;

  void empty(size_t p) const {  // the empty values, as GBuffer::allocate leaves them
    const Vec3 zero(0.0f);
    out.view_depth[p] = kInfinity;
    out.px[p] = out.py[p] = out.pz[p] = 0.0f;
    out.nx[p] = out.ny[p] = out.nz[p] = 0.0f;
    put3(out.ka, p, zero);
    put3(out.kd, p, zero);
    put3(out.ks, p, zero);
    put3(out.ke, p, zero);
    out.shininess[p] = 0.0f;
    if (gouraud) put3(out.gouraud, p, zero);
  }

  // Pixel x of the row whose image-plane coordinate is b, rays row_dir + a r
  // (perspective) or from row_origin + a r (orthographic); p in the stage.
  // a is the pixel's image-plane x, ImagePlane::a(camera, x).
  void covered(double a, double b, const DVec3& row_dir, const DVec3& row_origin,
               const PrimitiveResolve& pr, size_t p) const {
    const uint32_t vis = pr.visibility;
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
      n *= 1.0f / len;  // one division, not three
    } else {  // opposite vertex normals cancel: fall back to the face normal
      n = pr.faceNormal();
    }
    const Material& m = *pr.material;
    Surface surface{m.ambient, m.diffuse, m.specular, m.emission, m.shininess};
    if (pr.shaded) {
      UvFootprint fp{};
      if (pr.textures->textured) uvFootprint(pr, image_plane, a, b, bary, fp);
      texturedSurface(pr, fp, bary, n, surface);
    }
    if (isBackFace(vis)) n = -n;  // two-sided lighting: face the viewer

    out.px[p] = pos.x;
    out.py[p] = pos.y;
    out.pz[p] = pos.z;
    out.nx[p] = n.x;
    out.ny[p] = n.y;
    out.nz[p] = n.z;
    out.view_depth[p] = camera.viewDepth(pos);
    put3(out.ka, p, surface.ka);
    put3(out.kd, p, surface.kd);
    put3(out.ks, p, surface.ks);
    put3(out.ke, p, surface.ke);
    out.shininess[p] = surface.shininess;
    if (gouraud) {
      put3(out.gouraud, p, float(bary.x) * pr.c0 + float(bary.y) * pr.c1 + float(bary.z) * pr.c2);
    }
  }
};

}  // namespace

bool resolveKernelAvailable() { return isaAvailable(Isa::Avx512); }

void resolveTile(const FrameGeometry& g, const FrameCamera& camera, const TileRect& rect,
                 GBuffer& gb, bool simd, bool planes_zero) {
  const bool gouraud = !gb.gouraud.x.empty();
  const bool coefficients = gb.hasPerPixelCoefficients();
  const bool perspective = camera.camera.projection == ProjectionType::Perspective;
  const PlanePointers planes(gb);
  Stage stage;
  const PlanePointers out(stage);
  StreamedPlanes streamed;
  for (const int i : {0, kMaterialPlane}) streamed.add(planes.plane(i), stage.v[i]);
  streamed.full = streamed.count;
  for (int i = 1; i < kCoefficientPlane; ++i) streamed.add(planes.plane(i), stage.v[i]);
  if (coefficients)
    for (int i = kCoefficientPlane; i < kGouraudPlane; ++i) streamed.add(planes.plane(i), stage.v[i]);
  if (gouraud)
    for (int i = kGouraudPlane; i < kMaterialPlane; ++i) streamed.add(planes.plane(i), stage.v[i]);
  const uint32_t* const visibility = gb.visibility.data();
  TilePrimitives& primitives = TilePrimitives::forThisThread();
  // The kernel addresses entries by 32-bit byte offsets: at most one entry per pixel.
  const bool kernel = simd && perspective && resolveKernelAvailable() &&
                      size_t(rect.x1 - rect.x0) * size_t(rect.y1 - rect.y0) <
                          size_t(INT32_MAX) / sizeof(PrimitiveResolve);
  primitives.prepare(g, camera, perspective, gouraud, visibility, size_t(gb.width), rect,
                     simd && resolveKernelAvailable());
  const DVec3 eye(camera.eye), f(camera.forward), r(camera.right), u(camera.up);
  const ImagePlane image_plane(camera);
  const PixelResolver pixel{g, camera, primitives, image_plane, r, perspective, gouraud, out};
  // Each column's image-plane x, once per tile rather than once per pixel
  // (a double division).
  thread_local std::vector<double> column_a;
  column_a.resize(size_t(rect.x1 - rect.x0));
  for (int x = rect.x0; x < rect.x1; ++x) column_a[size_t(x - rect.x0)] = image_plane.a(camera, x);
  ResolveSegmentInput segment;
  segment.entries = primitives.entries();
  segment.gouraud = gouraud;
  segment.coefficients = coefficients;
  segment.da = image_plane.da;
  for (int k = 0; k < 3; ++k) {
    segment.right[k] = r[k];
    segment.eye[k] = camera.eye[k];
    segment.forward[k] = camera.forward[k];
  }
  for (int y = rect.y0; y < rect.y1; ++y) {
    // primaryRay's screen-to-view mapping, split into its row and column parts.
    const double ndc_y = 1.0 - 2.0 * (y + 0.5) / camera.height;
    const double b = ndc_y * camera.half_height;
    const DVec3 row_dir = f + b * u;        // perspective: d = row_dir + a r
    const DVec3 row_origin = eye + b * u;   // orthographic: o = row_origin + a r
    for (int x0 = rect.x0; x0 < rect.x1; x0 += kSegment) {
      const int x1 = std::min(rect.x1, x0 + kSegment);
      const int32_t* const entry = primitives.index(x0, y);
      const double* const a = column_a.data() + (x0 - rect.x0);
      // One pass over the segment's entries: which pixels show a primitive
      // (bit i: pixel x0 + i, for planes_zero) and the material plane, which
      // neither the kernel nor the scalar path writes.
      uint64_t covered = 0;
      for (int i = 0; i < x1 - x0; ++i) {
        const bool shows = entry[i] >= 0;
        covered |= uint64_t(shows) << i;
        const uint32_t m = shows ? primitives.entry(entry[i]).material_index : kNoMaterial;
        std::memcpy(&stage.v[kMaterialPlane][i], &m, sizeof m);
      }
      if (kernel) {
        // The kernel leaves the textured or vertex-coloured primitives beyond
        // its sampler and the face-normal fallbacks to the scalar path.
        uint64_t redo = 0;
        segment.entry = entry;
        segment.a = a;
        segment.count = x1 - x0;
        for (int k = 0; k < 3; ++k) segment.row_dir[k] = row_dir[k];
        // uvFootprint's neighbour one row down: ImagePlane's f + (b + db) u.
        const DVec3 row_dir_down = image_plane.f + (b + image_plane.db) * image_plane.u;
        for (int k = 0; k < 3; ++k) segment.row_dir_down[k] = row_dir_down[k];
#if TESSERA_HAVE_AVX512
        redo |= resolveSegmentAvx512(segment, &stage.v[0][0]);
#endif
        for (; redo != 0; redo &= redo - 1) {
          const int i = __builtin_ctzll(redo);
          pixel.covered(a[i], b, row_dir, row_origin, primitives.entry(entry[i]), size_t(i));
        }
      } else {
        for (int i = 0; i < x1 - x0; ++i) {  // i: the pixel's place in the stage
          if (entry[i] >= 0) {
            pixel.covered(a[i], b, row_dir, row_origin, primitives.entry(entry[i]), size_t(i));
          } else {
            pixel.empty(size_t(i));
          }
        }
      }
      if (planes_zero) {
        streamCoveredLines(streamed, gb.index(x0, y), x1 - x0, covered);
      } else {
        streamRows(streamed, 0, streamed.count, gb.index(x0, y), 0, x1 - x0);
      }
    }
  }
#if defined(__SSE2__)
  _mm_sfence();  // the streamed stores are visible before the task completes
#endif
}

}  // namespace tessera::raster

namespace tessera::raster {

AlphaTest::AlphaTest(const FrameGeometry& geometry, const FrameCamera& camera)
    : geometry_(&geometry),
      camera_(&camera),
      perspective_(camera.camera.projection == ProjectionType::Perspective) {}

void AlphaTest::prepare(uint32_t visibility) {
  if (primitive_.visibility != visibility)
    preparePrimitive(*geometry_, *camera_, perspective_, false, visibility, primitive_);
}

bool AlphaTest::passes(int x, int y) const {
  const PrimitiveResolve& pr = primitive_;
  const ImagePlane ip(*camera_);
  const double a = ip.a(*camera_, x), b = ip.b(*camera_, y);
  double b1 = 1.0 / 3.0, b2 = 1.0 / 3.0;
  DVec3 bary(1.0 / 3.0);
  if (planeBarycentrics(pr, ip, a, b, b1, b2)) clampBarycentrics(b1, b2, bary);
  const Material& m = *pr.material;
  float alpha = m.base_color.a;
  if (pr.textures->base_color.texture) {
    UvFootprint fp;
    uvFootprint(pr, ip, a, b, bary, fp);
    alpha *= sampleAt(pr.textures->base_color, fp).a;
  }
  if (pr.colored) alpha *= vertexColor(pr, bary).a;
  return alpha >= m.alpha_cutoff;
}

}  // namespace tessera::raster
