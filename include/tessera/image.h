// A linear RGBA float image, planar (one plane per channel), row 0 at the top.
#pragma once

#include <vector>

#include <tessera/plane.h>

namespace tessera {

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
