#include "materials.h"

namespace reference {

namespace {

Coefficients mapped(const tessera::Material& mat, const D3& base, double metallic, double roughness) {
  const double m = clamp(metallic, 0.0, 1.0);
  const double rho = clamp(roughness, 0.0, 1.0);
  Coefficients c;
  c.kd = base * (1.0 - m);
  c.ks = D3(0.04) * (1.0 - m) + base * m;
  c.ka = base;
  const double rho4 = rho * rho * rho * rho;
  c.shininess = rho4 > 0.0 ? clamp(2.0 / rho4 - 2.0, 1.0, 2048.0) : 2048.0;
  c.ke = d3(mat.emission);
  // extras.phong's fields replace their own coefficient.
  if (mat.phong_fixed & tessera::kPhongAmbient) c.ka = d3(mat.ambient);
  if (mat.phong_fixed & tessera::kPhongDiffuse) c.kd = d3(mat.diffuse);
  if (mat.phong_fixed & tessera::kPhongSpecular) c.ks = d3(mat.specular);
  if (mat.phong_fixed & tessera::kPhongShininess) c.shininess = mat.shininess;
  return c;
}

D4 sample(const tessera::Scene& scene, const tessera::TextureRef& ref, const SurfaceUv& uv,
          Unsure& unsure) {
  if (!ref.valid() || ref.texcoord > 1) return D4(1.0);
  return sampleTexture(*scene.textures[size_t(ref.texture)], ref, uv.set[ref.texcoord], unsure);
}

D4 baseColor(const tessera::Scene& scene, const RefTriangle& tri, const D3& w, const SurfaceUv& uv,
             Unsure& unsure) {
  const tessera::Material& m = scene.materials[tri.material];
  D4 b = d4(m.base_color) * sample(scene, m.base_color_texture, uv, unsure);
  if (tri.colored) b *= w.x * tri.v[0].color + w.y * tri.v[1].color + w.z * tri.v[2].color;
  return b;
}

}  // namespace

Coefficients texturedCoefficients(const tessera::Scene& scene, const RefTriangle& tri, const D3& w,
                                  const SurfaceUv& uv, Unsure& unsure) {
  const tessera::Material& m = scene.materials[tri.material];
  const D4 base = baseColor(scene, tri, w, uv, unsure);
  const D4 mr = sample(scene, m.metallic_roughness_texture, uv, unsure);
  Coefficients c = mapped(m, D3(base), m.metallic * mr.b, m.roughness * mr.g);
  if (!(m.phong_fixed & tessera::kPhongEmission)) c.ke *= D3(sample(scene, m.emissive_texture, uv, unsure));
  return c;
}

Coefficients pointCoefficients(const tessera::Scene& scene, const RefTriangle& tri, const D3& w,
                               Unsure& unsure) {
  SurfaceUv uv;
  for (int s = 0; s < 2; ++s) {
    const D2 at = w.x * tri.v[0].uv[s] + w.y * tri.v[1].uv[s] + w.z * tri.v[2].uv[s];
    uv.set[s] = {at, at, at};  // no derivatives: level 0
  }
  return texturedCoefficients(scene, tri, w, uv, unsure);
}

double baseAlpha(const tessera::Scene& scene, const RefTriangle& tri, const D3& w, const SurfaceUv& uv,
                 Unsure& unsure) {
  return baseColor(scene, tri, w, uv, unsure).a;
}

}  // namespace reference
