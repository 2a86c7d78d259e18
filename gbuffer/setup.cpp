#include "gbuffer/setup.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <tessera/gbuffer.h>
#include "gbuffer/limits.h"

namespace tessera::raster {
namespace {

// floor(a / 256) and ceil(a / 256): >> is an arithmetic (flooring) shift in C++20.
static_assert(kSubpixelScale == 256);
inline int64_t floorSubpixel(int64_t a) { return a >> kSubpixelBits; }
inline int64_t ceilSubpixel(int64_t a) { return -((-a) >> kSubpixelBits); }

}  // namespace

SetupResult setupTriangle(const Vec4 v[3], int width, int height, bool cull_back_faces,
                          uint32_t primitive, TriangleSetup& out) {
  const SnappedVertex snapped[3] = {snapVertex(v[0], width, height),
                                    snapVertex(v[1], width, height),
                                    snapVertex(v[2], width, height)};
  return setupSnapped(snapped, width, height, cull_back_faces, primitive, out);
}

SetupResult setupSnapped(const SnappedVertex v[3], int width, int height, bool cull_back_faces,
                         uint32_t primitive, TriangleSetup& out) {
  if (!(v[0].valid && v[1].valid && v[2].valid)) return SetupResult::Degenerate;
  int32_t sx[3] = {v[0].x, v[1].x, v[2].x}, sy[3] = {v[0].y, v[1].y, v[2].y};
  float depth[3] = {v[0].depth, v[1].depth, v[2].depth};
  const int64_t area = int64_t(sx[1] - sx[0]) * (sy[2] - sy[0]) -
                       int64_t(sy[1] - sy[0]) * (sx[2] - sx[0]);
  if (area == 0) return SetupResult::Degenerate;
  const bool back_face = area > 0;  // front faces have negative screen area
  if (back_face && cull_back_faces) return SetupResult::BackFaceCulled;
  if (!back_face) {  // make the orientation positive
    std::swap(sx[1], sx[2]);
    std::swap(sy[1], sy[2]);
    std::swap(depth[1], depth[2]);
  }

  // Pixel centres at 256 x + 128 inside [min, max] of the snapped vertices.
  const int64_t half = kSubpixelScale / 2;
  const int32_t lo_x = std::min({sx[0], sx[1], sx[2]}), hi_x = std::max({sx[0], sx[1], sx[2]});
  const int32_t lo_y = std::min({sy[0], sy[1], sy[2]}), hi_y = std::max({sy[0], sy[1], sy[2]});
  out.min_x = int32_t(std::max<int64_t>(0, ceilSubpixel(lo_x - half)));
  out.min_y = int32_t(std::max<int64_t>(0, ceilSubpixel(lo_y - half)));
  out.max_x = int32_t(std::min<int64_t>(width - 1, floorSubpixel(hi_x - half)));
  out.max_y = int32_t(std::min<int64_t>(height - 1, floorSubpixel(hi_y - half)));
  if (out.min_x > out.max_x || out.min_y > out.max_y) return SetupResult::Empty;

  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    out.x[i] = sx[i];
    out.y[i] = sy[i];
    out.bias[i] = isTopLeftEdge(sx[i], sy[i], sx[j], sy[j]) ? 0 : -1;
  }

  // Depth is affine in screen space; its plane through the snapped vertices.
  const double x0 = double(sx[0]) / kSubpixelScale, y0 = double(sy[0]) / kSubpixelScale;
  const double x1 = double(sx[1]) / kSubpixelScale - x0, y1 = double(sy[1]) / kSubpixelScale - y0;
  const double x2 = double(sx[2]) / kSubpixelScale - x0, y2 = double(sy[2]) / kSubpixelScale - y0;
  const double z1 = double(depth[1]) - depth[0], z2 = double(depth[2]) - depth[0];
  const double det = x1 * y2 - x2 * y1;
  out.depth0 = depth[0];
  out.depth_dx = float((z1 * y2 - z2 * y1) / det);
  out.depth_dy = float((z2 * x1 - z1 * x2) / det);
  out.x0f = float(x0);
  out.y0f = float(y0);
  out.visibility = primitive | (back_face ? kBackFaceBit : 0u);
  return SetupResult::Ok;
}

}  // namespace tessera::raster
