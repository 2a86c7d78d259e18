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

void GBuffer::reshape(int w, int h, bool with_gouraud) {
  const size_t n = size_t(w) * size_t(h);
  const bool same = w == width && h == height && depth.size() == n && shininess.size() == n &&
                    (with_gouraud ? gouraud.x.size() == n : gouraud.x.empty());
  if (same) return;
  // A new shape: every plane's memory is first touched (in parallel, on huge
  // pages), not filled: the G-buffer pass writes every plane at every pixel,
  // and clearing 182 MB first was a second full write of it.
  width = w;
  height = h;
  for (Plane<float>* p : {&depth, &view_depth, &shininess}) p->resizeUninitialized(n);
  visibility.resizeUninitialized(n);
  for (Plane3* p : {&position, &normal, &ka, &kd, &ks, &ke}) p->resizeUninitialized(n);
  if (with_gouraud) {
    gouraud.resizeUninitialized(n);
  } else {
    gouraud = Plane3{};  // frees the planes
  }
}

}  // namespace tessera
