// Which triangles a ray through a screen point can hit, by 8x8-pixel bins:
// a triangle is listed in every bin its projected bounding box (grown by a
// pixel) touches, and in every bin when a vertex is not in front of the eye
// (perspective), where the projection of the vertices no longer bounds it.
// Only a speed-up: a ray is still tested against every listed triangle, in
// draw order.
#pragma once

#include <vector>

#include "camera_rays.h"
#include "world_triangles.h"

namespace reference {

class ScreenBins {
 public:
  ScreenBins(const RefCamera& cam, const std::vector<RefTriangle>& tris);
  // Triangle indices, ascending, for the screen point (sx, sy) in pixels.
  const std::vector<int>& at(double sx, double sy) const;

 private:
  static constexpr int kBin = 8;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> bins_;
  std::vector<int> all_;
};

}  // namespace reference
