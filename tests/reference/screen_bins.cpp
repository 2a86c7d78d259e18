#include "screen_bins.h"

namespace reference {

ScreenBins::ScreenBins(const RefCamera& cam, const std::vector<RefTriangle>& tris) {
  cols_ = (cam.width + kBin - 1) / kBin;
  rows_ = (cam.height + kBin - 1) / kBin;
  bins_.resize(size_t(cols_) * size_t(rows_));
  for (int i = 0; i < int(tris.size()); ++i) {
    all_.push_back(i);
    double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
    bool bounded = true;
    for (const RefVertex& v : tris[size_t(i)].v) {
      const D3 d = v.p - cam.eye;
      const double z = glm::dot(d, cam.forward);
      if (!cam.ortho && !(z > 1e-9)) bounded = false;
      const double scale = cam.ortho ? 1.0 : z;
      const double a = glm::dot(d, cam.right) / (scale * cam.half_w);
      const double b = glm::dot(d, cam.up) / (scale * cam.half_h);
      const double sx = (a + 1.0) / 2.0 * cam.width, sy = (1.0 - b) / 2.0 * cam.height;
      x0 = std::min(x0, sx);
      x1 = std::max(x1, sx);
      y0 = std::min(y0, sy);
      y1 = std::max(y1, sy);
    }
    int bx0 = 0, by0 = 0, bx1 = cols_ - 1, by1 = rows_ - 1;
    if (bounded) {
      if (x1 < -1.0 || y1 < -1.0 || x0 > cam.width + 1.0 || y0 > cam.height + 1.0) continue;
      bx0 = std::max(0, int(std::floor((x0 - 1.0) / kBin)));
      by0 = std::max(0, int(std::floor((y0 - 1.0) / kBin)));
      bx1 = std::min(cols_ - 1, int(std::floor((x1 + 1.0) / kBin)));
      by1 = std::min(rows_ - 1, int(std::floor((y1 + 1.0) / kBin)));
    }
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) bins_[size_t(by) * size_t(cols_) + size_t(bx)].push_back(i);
  }
}

const std::vector<int>& ScreenBins::at(double sx, double sy) const {
  const int bx = int(std::floor(sx / kBin)), by = int(std::floor(sy / kBin));
  if (bx < 0 || by < 0 || bx >= cols_ || by >= rows_) return all_;
  return bins_[size_t(by) * size_t(cols_) + size_t(bx)];
}

}  // namespace reference
