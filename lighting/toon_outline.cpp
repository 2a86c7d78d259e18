#include "lighting/toon_outline.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <tbb/parallel_for.h>

namespace tessera {
namespace {

bool isEdgeAgainst(const GBuffer& gb, size_t p, size_t q, const ToonSettings& s) {
  if (!isCovered(gb.visibility[q])) return true;
  const float zp = gb.view_depth[p], zq = gb.view_depth[q];
  if (zp > zq) return false;  // the nearer pixel draws the line
  if (zq - zp > s.depth_threshold * std::max(zp, 1e-6f)) return true;
  return glm::dot(gb.normal.get(p), gb.normal.get(q)) < s.normal_threshold;
}

}  // namespace

size_t drawToonOutlines(const GBuffer& gb, const ToonSettings& s, RgbaImage& image) {
  if (s.outline_width <= 0) return 0;
  const int w = s.outline_width;
  // Decide from the G-buffer alone, then paint, so the result does not
  // depend on the order pixels are visited.
  std::vector<uint8_t> outline(gb.pixelCount(), 0);
  std::atomic<size_t> count{0};
  tbb::parallel_for(0, gb.height, [&](int y) {
    size_t row_count = 0;
    for (int x = 0; x < gb.width; ++x) {
      const size_t p = gb.index(x, y);
      if (!isCovered(gb.visibility[p])) continue;
      bool edge = false;
      for (int dy = -w; dy <= w && !edge; ++dy) {
        for (int dx = -w; dx <= w && !edge; ++dx) {
          if ((dx == 0 && dy == 0) || std::abs(dx) + std::abs(dy) > w) continue;
          const int qx = x + dx, qy = y + dy;
          if (qx < 0 || qy < 0 || qx >= gb.width || qy >= gb.height) continue;
          edge = isEdgeAgainst(gb, p, gb.index(qx, qy), s);
        }
      }
      if (edge) {
        outline[p] = 1;
        ++row_count;
      }
    }
    count += row_count;
  });
  tbb::parallel_for(size_t(0), gb.pixelCount(), [&](size_t p) {
    if (!outline[p]) return;
    image.r[p] = image.g[p] = image.b[p] = 0.0f;
    image.a[p] = 1.0f;
  });
  return count.load();
}

}  // namespace tessera
