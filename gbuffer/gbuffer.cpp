#include <tessera/gbuffer.h>

namespace tessera {
namespace {

// The per-pixel coefficient planes, all five.
void freeCoefficientPlanes(GBuffer& g) {
  g.ka = Plane3{};
  g.kd = Plane3{};
  g.ks = Plane3{};
  g.ke = Plane3{};
  g.shininess.clear();
}

// One coefficient per pixel: a copy of its per-pixel plane where that is
// whole (a G-buffer filled by hand may set only some), else the table
// expanded by material (zero without a material plane).
template <class Pick>
Plane<float> expanded(const GBuffer& g, const Plane<float>* per_pixel, Pick pick) {
  const size_t n = g.pixelCount();
  if (per_pixel->size() == n) return *per_pixel;
  Plane<float> out(n, 0.0f);
  if (g.material.size() != n) return out;
  float* const dst = out.data();
  const uint32_t* const material = g.material.data();
  const size_t count = g.material_coefficients.size();
  for (size_t i = 0; i < n; ++i)
    if (material[i] < count) dst[i] = pick(g.material_coefficients[material[i]]);
  return out;
}

template <Vec3 SurfaceCoefficients::*kField>
Plane3 expanded3(const GBuffer& g, const Plane3& per_pixel) {
  Plane3 out;
  out.x = expanded(g, &per_pixel.x, [](const SurfaceCoefficients& c) { return (c.*kField).x; });
  out.y = expanded(g, &per_pixel.y, [](const SurfaceCoefficients& c) { return (c.*kField).y; });
  out.z = expanded(g, &per_pixel.z, [](const SurfaceCoefficients& c) { return (c.*kField).z; });
  return out;
}

}  // namespace

Plane3 GBuffer::ambientPlane() const { return expanded3<&SurfaceCoefficients::ka>(*this, ka); }
Plane3 GBuffer::diffusePlane() const { return expanded3<&SurfaceCoefficients::kd>(*this, kd); }
Plane3 GBuffer::specularPlane() const { return expanded3<&SurfaceCoefficients::ks>(*this, ks); }
Plane3 GBuffer::emissionPlane() const { return expanded3<&SurfaceCoefficients::ke>(*this, ke); }
Plane<float> GBuffer::shininessPlane() const {
  return expanded(*this, &shininess, [](const SurfaceCoefficients& c) { return c.shininess; });
}

void GBuffer::allocate(int w, int h, bool with_gouraud, bool per_pixel_coefficients) {
  width = w;
  height = h;
  const size_t n = pixelCount();
  depth.assign(n, -1.0f);
  visibility.assign(n, kNoPrimitive);
  view_depth.assign(n, kInfinity);
  position.resize(n, 0.0f);
  normal.resize(n, 0.0f);
  material.assign(n, kNoMaterial);
  material_coefficients.clear();
  if (per_pixel_coefficients) {
    ka.resize(n, 0.0f);
    kd.resize(n, 0.0f);
    ks.resize(n, 0.0f);
    ke.resize(n, 0.0f);
    shininess.assign(n, 0.0f);
  } else {
    freeCoefficientPlanes(*this);
  }
  if (with_gouraud) {
    gouraud.resize(n, 0.0f);
  } else {
    gouraud = Plane3{};  // frees the planes
  }
}

bool GBuffer::reshape(int w, int h, bool with_gouraud, bool per_pixel_coefficients) {
  const size_t n = size_t(w) * size_t(h);
  // Every plane a frame may have lent to its image (RenderSettings::
  // image_takes_gbuffer_planes) is checked too.
  const bool same = w == width && h == height && depth.size() == n && material.size() == n &&
                    view_depth.size() == n && position.x.size() == n && position.y.size() == n &&
                    (per_pixel_coefficients ? shininess.size() == n : shininess.empty()) &&
                    (with_gouraud ? gouraud.x.size() == n : gouraud.x.empty());
  if (same) return false;
  // A new shape: the planes are neither filled nor first touched. The pass
  // writes every plane at every pixel, so clearing them first was a second
  // full write; and touching them all ahead (in parallel) faulted in the
  // pages of planes that, on fresh memory, hold nothing but empty pixels
  // there (the rows above a horizon) and need not be written at all.
  width = w;
  height = h;
  depth.resizeUntouched(n);
  visibility.resizeUntouched(n);
  view_depth.resizeUntouched(n);
  material.resizeUntouched(n);
  bool zeroed = true;
  for (Plane3* p : {&position, &normal}) zeroed = p->resizeUntouched(n) && zeroed;
  if (per_pixel_coefficients) {
    zeroed = shininess.resizeUntouched(n) && zeroed;
    for (Plane3* p : {&ka, &kd, &ks, &ke}) zeroed = p->resizeUntouched(n) && zeroed;
  } else {
    freeCoefficientPlanes(*this);
  }
  if (with_gouraud) {
    zeroed = gouraud.resizeUntouched(n) && zeroed;
  } else {
    gouraud = Plane3{};  // frees the planes
  }
  return zeroed;
}

}  // namespace tessera
