// A surface's Phong coefficients from its material: the constants of an
// untextured material, or the metallic-roughness mapping redone with the
// sampled base colour (x factor x COLOR_0), metallic (B) and roughness (G)
// and the emissive texture (docs/scene-conventions.md, "Materials"), with
// the fields extras.phong fixed kept. The resolve does this per pixel; the
// flat and Gouraud variants where they evaluate the lighting sum (a
// polygon's centroid, a vertex), so every variant reads the same source.
#pragma once

#include <cstddef>
#include <cstdint>

#include <tessera/gbuffer.h>
#include <tessera/material.h>

#include "gbuffer/frame_geometry.h"
#include "scene/texture_sampling.h"

namespace tessera {

// SurfaceCoefficients: <tessera/gbuffer.h>.

// The mapping, with `sample(slot)` giving a texture's linear RGBA at the
// point and `colour` the interpolated COLOR_0 (or 1).
template <class Sample>
SurfaceCoefficients mappedCoefficients(const Material& m, const MaterialTextures& t, Vec4 colour,
                                       bool coloured, Sample sample) {
  Vec4 base = m.base_color;
  if (t.base_color.texture) base *= sample(t.base_color);
  if (coloured) base *= colour;
  float metallic = m.metallic, roughness = m.roughness;
  if (t.metallic_roughness.texture) {
    const Vec4 mr = sample(t.metallic_roughness);
    roughness *= mr.g;
    metallic *= mr.b;
  }
  const PhongCoefficients c = mapMetallicRoughness(Vec3(base), metallic, roughness);
  const uint8_t fixed = m.phong_fixed;
  SurfaceCoefficients out;
  out.ka = (fixed & kPhongAmbient) ? m.ambient : c.ka;
  out.kd = (fixed & kPhongDiffuse) ? m.diffuse : c.kd;
  out.ks = (fixed & kPhongSpecular) ? m.specular : c.ks;
  out.shininess = (fixed & kPhongShininess) ? m.shininess : c.shininess;
  out.ke = m.emission;
  if (!(fixed & kPhongEmission) && t.emissive.texture) out.ke *= Vec3(sample(t.emissive));
  return out;
}

// An untextured material's coefficients (what extras.phong or the loader's
// mapping gave it): what the G-buffer's material table holds.
inline SurfaceCoefficients materialCoefficients(const Material& m) {
  return {m.ambient, m.diffuse, m.specular, m.emission, m.shininess};
}

// At vertex v, and at primitive p's centroid (the mean of its vertices' UVs
// and colours). Textures are sampled at level 0: a point has no footprint.
SurfaceCoefficients coefficientsAtVertex(const FrameGeometry& g, size_t v);
SurfaceCoefficients coefficientsAtCentroid(const FrameGeometry& g, size_t p);

}  // namespace tessera
