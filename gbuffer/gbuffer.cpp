#include <tessera/gbuffer.h>

namespace tessera {

void GBuffer::allocate(int w, int h, bool with_gouraud) {
  width = w;
  height = h;
  const size_t n = pixelCount();
  depth.assign(n, -1.0f);
  visibility.assign(n, kNoPrimitive);
  view_depth.assign(n, kInfinity);
  position.resize(n, 0.0f);
  normal.resize(n, 0.0f);
  ka.resize(n, 0.0f);
  kd.resize(n, 0.0f);
  ks.resize(n, 0.0f);
  ke.resize(n, 0.0f);
  shininess.assign(n, 0.0f);
  if (with_gouraud) {
    gouraud.resize(n, 0.0f);
  } else {
    gouraud = Plane3{};  // frees the planes
  }
}

bool GBuffer::reshape(int w, int h, bool with_gouraud) {
  const size_t n = size_t(w) * size_t(h);
  const bool same = w == width && h == height && depth.size() == n && shininess.size() == n &&
                    (with_gouraud ? gouraud.x.size() == n : gouraud.x.empty());
  if (same) return false;
  // A new shape: the planes are neither filled nor first touched. The pass
  // writes every plane at every pixel, so clearing 182 MB first was a second
  // full write of it; and touching it all ahead (in parallel) faulted in the
  // pages of planes that, on fresh memory, hold nothing but empty pixels
  // there (the rows above a horizon) and need not be written at all.
  width = w;
  height = h;
  depth.resizeUntouched(n);
  visibility.resizeUntouched(n);
  view_depth.resizeUntouched(n);
  bool zeroed = shininess.resizeUntouched(n);
  for (Plane3* p : {&position, &normal, &ka, &kd, &ks, &ke}) zeroed = p->resizeUntouched(n) && zeroed;
  if (with_gouraud) {
    zeroed = gouraud.resizeUntouched(n) && zeroed;
  } else {
    gouraud = Plane3{};  // frees the planes
  }
  return zeroed;
}

}  // namespace tessera
