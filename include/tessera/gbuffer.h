// The G-buffer: what the raster stage leaves at every pixel for the
// lighting and post passes. Pure structure-of-arrays, row-major planes of
// width*height values (row 0 at the top), each plane cache-line aligned so
// SIMD kernels can stream a row.
//
// Layout, bytes per pixel:
//   depth          float    4   reversed-Z depth in [0, 1] (1 = near), -1 where empty
//   visibility     uint32   4   primitive id | kBackFaceBit; kNoPrimitive where empty
//   view_depth     float    4   -z_view (positive); +inf where empty (the Z AOV)
//   position       3 float 12   world-space position
//   normal         3 float 12   world-space shading normal, unit, facing the viewer
//                               when a back face of a double-sided material is drawn
//   ka, kd, ks, ke 12 float 48  material coefficients per pixel (so textures can vary
//                               them per pixel without a material look-up)
//   shininess      float    4
//                         ----
//                          88 bytes per pixel (1920x1080: 182 MB)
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

inline constexpr uint32_t kNoPrimitive = 0xFFFFFFFFu;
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
  Plane3 ka, kd, ks, ke;
  Plane<float> shininess;
  Plane3 gouraud;  // empty unless requested

  static constexpr int kBytesPerPixel = 88;

  GBuffer() = default;
  GBuffer(const GBuffer&) = delete;  // 180 MB at 1080p: never copied by accident
  GBuffer& operator=(const GBuffer&) = delete;
  GBuffer(GBuffer&&) = default;
  GBuffer& operator=(GBuffer&&) = default;

  size_t pixelCount() const { return size_t(width) * size_t(height); }
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }

  // Sizes every plane and clears it to the empty value.
  void allocate(int w, int h, bool with_gouraud);
  // Sizes every plane as allocate does, but leaves the values unset (reused
  // memory as it was, fresh memory not even touched: the G-buffer pass,
  // which writes every plane at every pixel tile by tile in parallel, faults
  // it in where it writes). Returns true when the shape is new and every
  // plane whose empty value is zero (all but depth, visibility and
  // view_depth) is fresh memory, all zero bits: the pass then need not write
  // those zeros at empty pixels, and pages of them holding only empty
  // pixels are never faulted in (they read as zeros).
  bool reshape(int w, int h, bool with_gouraud);
};

}  // namespace tessera
