// The G-buffer: what the raster stage leaves at every pixel for the
// lighting and post passes. Pure structure-of-arrays, row-major planes of
// width*height values (row 0 at the top), each plane cache-line aligned so
// SIMD kernels can stream a row.
//
// Layout, bytes per pixel:
//   depth          float    4   reversed-Z depth in [0, 1] (1 = near), -1 where empty
//   visibility     uint32   4   primitive id | kBackFaceBit; kNoPrimitive where empty
//   view_depth     float    4   -z_view (positive); +inf where empty (the Z AOV)
//   position       3 float 12   world-space position; 0 where empty
//   normal         3 float 12   world-space shading normal, unit, facing the viewer
//                               when a back face of a double-sided material is
//                               drawn; 0 where empty
//   material       uint32   4   the scene's material index; kNoMaterial where empty
//                         ----
//                          40 bytes per pixel (1920x1080: 83 MB)
//
// The Phong coefficients (ka, kd, ks, ke, shininess) of a pixel come from
// one of two places:
//   - material_coefficients[material[i]], the material's own coefficients:
//     a frame whose materials have no textures and whose meshes no vertex
//     colours, where every pixel of a material has the same coefficients;
//   - the per-pixel planes ka, kd, ks, ke (xyz each) and shininess, 52 more
//     bytes a pixel (1080p: 108 MB), present only when the coefficients vary
//     within a material (textures, vertex colours) or were asked for (the
//     G-buffer pass's RasterSettings::per_pixel_coefficients, which the
//     tests use, or allocate's default for a G-buffer filled by hand).
//     They then hold every pixel's coefficients.
// coefficients(i) reads either; a covered pixel whose material is not in
// the table reads as zero coefficients, in every reader. A frame drawn without the planes moves 56%
// less memory through the G-buffer and lighting passes.
//
//   gouraud        3 float 12   vertex-lit colour, only when Gouraud shading is asked for
//
// Primitive ids index the frame's primitive table (gbuffer/frame_geometry.h),
// which gives the triangle's vertices and material.
#pragma once

#include <cstdint>
#include <vector>

#include <tessera/math.h>
#include <tessera/plane.h>

namespace tessera {

struct Plane3 {
  Plane<float> x, y, z;
  void resize(size_t n, float v) { x.assign(n, v); y.assign(n, v); z.assign(n, v); }
  void resizeUninitialized(size_t n) {
    x.resizeUninitialized(n);
    y.resizeUninitialized(n);
    z.resizeUninitialized(n);
  }
  // Plane::resizeUntouched for the three: whether all three are now zero.
  bool resizeUntouched(size_t n) {
    const bool zx = x.resizeUntouched(n), zy = y.resizeUntouched(n), zz = z.resizeUntouched(n);
    return zx && zy && zz;
  }
  Vec3 get(size_t i) const { return Vec3(x[i], y[i], z[i]); }
  void set(size_t i, const Vec3& v) { x[i] = v.x; y[i] = v.y; z[i] = v.z; }
};

// A surface's Phong coefficients (docs/shading-model.md "Inputs at a
// surface point"): 13 floats, in this order (the lighting kernels read the
// table as floats).
struct SurfaceCoefficients {
  Vec3 ka{0.0f}, kd{0.0f}, ks{0.0f}, ke{0.0f};
  float shininess = 0.0f;
};
static_assert(sizeof(SurfaceCoefficients) == 13 * sizeof(float));
inline constexpr int kCoefficientFloats = 13;

inline constexpr uint32_t kNoPrimitive = 0xFFFFFFFFu;
inline constexpr uint32_t kNoMaterial = 0xFFFFFFFFu;
inline constexpr uint32_t kBackFaceBit = 0x80000000u;
inline constexpr uint32_t kPrimitiveMask = 0x7FFFFFFFu;

inline bool isCovered(uint32_t visibility) { return visibility != kNoPrimitive; }
inline uint32_t primitiveOf(uint32_t visibility) { return visibility & kPrimitiveMask; }
inline bool isBackFace(uint32_t visibility) { return (visibility & kBackFaceBit) != 0; }

struct GBuffer {
  int width = 0, height = 0;
  Plane<float> depth;
  Plane<uint32_t> visibility;
  Plane<float> view_depth;
  Plane3 position, normal;
  Plane<uint32_t> material;
  // Per material of the scene (its materials' order), what its pixels hold
  // without the per-pixel planes.
  std::vector<SurfaceCoefficients> material_coefficients;
  Plane3 ka, kd, ks, ke;   // empty unless hasPerPixelCoefficients()
  Plane<float> shininess;  // likewise
  Plane3 gouraud;  // empty unless requested

  static constexpr int kBytesPerPixel = 40;
  static constexpr int kCoefficientBytesPerPixel = 52;  // the per-pixel planes

  GBuffer() = default;
  GBuffer(const GBuffer&) = delete;  // 83-190 MB at 1080p: never copied by accident
  GBuffer& operator=(const GBuffer&) = delete;
  GBuffer(GBuffer&&) = default;
  GBuffer& operator=(GBuffer&&) = default;

  size_t pixelCount() const { return size_t(width) * size_t(height); }
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }

  // All five planes, every pixel (a G-buffer filled by hand that sets only
  // some of them reads as the material table).
  bool hasPerPixelCoefficients() const {
    const size_t n = pixelCount();
    const auto whole = [n](const Plane3& p) {
      return p.x.size() == n && p.y.size() == n && p.z.size() == n;
    };
    return n > 0 && shininess.size() == n && whole(ka) && whole(kd) && whole(ks) && whole(ke);
  }
  // The coefficients at pixel i, from the planes or the material table; all
  // zero where no primitive is visible (or the material is not in the table).
  SurfaceCoefficients coefficients(size_t i) const {
    if (hasPerPixelCoefficients()) return {ka.get(i), kd.get(i), ks.get(i), ke.get(i), shininess[i]};
    const uint32_t m = material[i];
    return m < material_coefficients.size() ? material_coefficients[m] : SurfaceCoefficients{};
  }

  // One coefficient per pixel as a plane of its own (copied from its
  // per-pixel plane where that has every pixel, else expanded from the
  // material table), zero where empty: for readers that want a plane either
  // way (the albedo AOV is diffusePlane()).
  Plane3 ambientPlane() const;
  Plane3 diffusePlane() const;
  Plane3 specularPlane() const;
  Plane3 emissionPlane() const;
  Plane<float> shininessPlane() const;

  // Sizes every plane and clears it to the empty value (and the material
  // table to none); the per-pixel
  // coefficient planes only with per_pixel_coefficients (a G-buffer filled
  // by hand sets its coefficients there).
  void allocate(int w, int h, bool with_gouraud, bool per_pixel_coefficients = true);
  // Sizes every plane as allocate does, but leaves the values unset (reused
  // memory as it was, fresh memory not even touched: the G-buffer pass,
  // which writes every plane at every pixel tile by tile in parallel, faults
  // it in where it writes). Returns true when the shape is new and every
  // plane whose empty value is zero (all but depth, visibility and
  // view_depth and material) is fresh memory, all zero bits: the pass then
  // need not write those zeros at empty pixels, and pages of them holding
  // only empty pixels are never faulted in (they read as zeros). The
  // per-pixel coefficient planes are kept, made or freed as asked.
  bool reshape(int w, int h, bool with_gouraud, bool per_pixel_coefficients);
};

}  // namespace tessera
