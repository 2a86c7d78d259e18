// A linear RGBA float image, planar (one plane per channel), row 0 at the
// top, and the pixel rectangles that name a part of one.
#pragma once

#include <vector>

#include <tessera/plane.h>

namespace tessera {

// A rectangle of pixels [x0, x1) x [y0, y1), in a full frame's pixel
// coordinates (row 0 at the top): a region of a frame.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  bool intersects(const PixelRect& o) const {
    return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
  }
  friend bool operator==(const PixelRect&, const PixelRect&) = default;
};

struct RgbaImage {
  int width = 0, height = 0;
  Plane<float> r, g, b, a;

  RgbaImage() = default;
  RgbaImage(int w, int h) { reset(w, h); }

  // Sizes the image and clears it to transparent black, reusing the planes'
  // memory when the size is unchanged (a fresh 1080p image costs page faults).
  // Sizes the image, leaving the values unset: for passes that write every pixel.
  void resizeUninitialized(int w, int h) {
    width = w;
    height = h;
    const size_t n = size_t(w) * size_t(h);
    r.resizeUninitialized(n);
    g.resizeUninitialized(n);
    b.resizeUninitialized(n);
    a.resizeUninitialized(n);
  }

  void reset(int w, int h) {
    width = w;
    height = h;
    const size_t n = size_t(w) * size_t(h);
    r.assign(n, 0.0f);
    g.assign(n, 0.0f);
    b.assign(n, 0.0f);
    a.assign(n, 0.0f);
  }
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

}  // namespace tessera
