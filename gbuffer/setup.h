// Triangle setup: one clipped triangle snapped to the fixed-point grid
// (gbuffer/limits.h), oriented, its edge functions' top-left biases and its
// depth plane computed once, for every tile it lands in.
//
// Screen space has x to the right and y down, pixel (x, y) covering
// [x, x+1) x [y, y+1) with its sample at the centre. An edge function
//   E_ab(p) = (b.x - a.x)(p.y - a.y) - (b.y - a.y)(p.x - a.x)
// is positive inside a triangle whose signed area E_01(v2) is positive; the
// setup reorders vertices so that holds. Counter-clockwise triangles in NDC
// (glTF front faces) have negative area in screen space, because y flips.
#pragma once

#include <cmath>
#include <cstdint>

#include <tessera/math.h>
#include "gbuffer/limits.h"

namespace tessera::raster {

struct TriangleSetup {
  int32_t x[3], y[3];     // vertices, 1/256 pixel, positive orientation
  int32_t bias[3];        // 0 for a top or left edge (inclusive), -1 otherwise
  int32_t min_x, min_y;   // pixel bounding box, inclusive, clamped to the image
  int32_t max_x, max_y;
  float depth0;           // reversed-Z depth at (x0f, y0f)
  float depth_dx, depth_dy;  // depth gradient per pixel
  float x0f, y0f;         // vertex 0 in pixels
  uint32_t visibility;    // primitive id | kBackFaceBit
};

enum class SetupResult { Ok, Degenerate, BackFaceCulled, Empty };

// std::llround(d) for |d| < 2^62 (rounding halves away from zero), without
// the library call: d minus its truncation is exact in double, so comparing
// that remainder with +-0.5 decides the rounding exactly.
inline int64_t roundHalfAway(double d) {
  const int64_t t = int64_t(d);  // towards zero
  const double r = d - double(t);
  return t + int64_t(r >= 0.5) - int64_t(r <= -0.5);
}

// v are clip-space vertices (w > 0, inside the guard band), in the
// primitive's counter-clockwise front-face order.
SetupResult setupTriangle(const Vec4 v[3], int width, int height, bool cull_back_faces,
                          uint32_t primitive, TriangleSetup& out);

// A vertex on the fixed-point grid: the per-vertex half of setupTriangle,
// which the binner runs once per vertex (shared by about six triangles in a
// mesh) in a loop without dependencies instead of three times per triangle.
struct SnappedVertex {
  int32_t x, y;  // 1/256 pixel
  float depth;   // reversed-Z z / w
  // False when the projection is unusable: w <= 0 or a NaN or runaway
  // coordinate, which rounding near w = 0 can produce even for vertices the
  // clipper kept (found by fuzzing). setupSnapped drops such triangles.
  bool valid;
};
inline SnappedVertex snapVertex(const Vec4& v, int width, int height);

// setupTriangle from snapVertex's vertices: setupTriangle(v) is exactly
// setupSnapped({snapVertex(v[0]), snapVertex(v[1]), snapVertex(v[2])}).
SetupResult setupSnapped(const SnappedVertex v[3], int width, int height, bool cull_back_faces,
                         uint32_t primitive, TriangleSetup& out);

inline SnappedVertex snapVertex(const Vec4& v, int width, int height) {
  const double inv_w = 1.0 / double(v.w);
  const double px = (double(v.x) * inv_w + 1.0) * 0.5 * width;
  const double py = (1.0 - double(v.y) * inv_w) * 0.5 * height;  // row 0 at the top
  // Twice the guard band: past it the vertex cannot be one the clipper kept.
  constexpr double kLimit = 2.0 * kGuardBandPixels + kMaxImageSide;
  if (!(v.w > 0.0f && std::abs(px) <= kLimit && std::abs(py) <= kLimit))  // false for NaN
    return SnappedVertex{0, 0, 0.0f, false};
  return SnappedVertex{int32_t(roundHalfAway(px * double(kSubpixelScale))),
                       int32_t(roundHalfAway(py * double(kSubpixelScale))),
                       float(double(v.z) * inv_w), true};
}

// An edge from a to b is a top edge (horizontal, interior below) or a left
// edge (interior to its right): samples exactly on it are inside.
inline bool isTopLeftEdge(int32_t ax, int32_t ay, int32_t bx, int32_t by) {
  const int32_t dx = bx - ax, dy = by - ay;
  return dy < 0 || (dy == 0 && dx > 0);
}

}  // namespace tessera::raster
