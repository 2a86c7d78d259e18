// A surface point's Phong coefficients from its material
// (scene-conventions.md "Materials"): each coefficient extras.phong fixed is
// the material's own; every other one comes from the metallic-roughness
// mapping of base colour B = factor x baseColor texture x COLOR_0, metallic
// m and roughness rho (the metallic-roughness texture's B and G channels):
//
//   kd = B (1 - m)    ks = mix(0.04, B, m)    ka = B
//   alpha = clamp(2 / rho^4 - 2, 1, 2048)     ke = emission x emissive texture
#pragma once

#include <tessera/scene.h>

#include "textures.h"
#include "world_triangles.h"

namespace reference {

struct Coefficients {
  D3 ka, kd, ks, ke;
  double shininess = 1;
};

// The texcoord footprints of both sets at a sample (see textures.h).
struct SurfaceUv {
  Footprint set[2];
};

// Phong and toon: textures and vertex colours included.
Coefficients texturedCoefficients(const tessera::Scene& scene, const RefTriangle& tri,
                                  const D3& w, const SurfaceUv& uv, Unsure& unsure);

// Gouraud and flat: the same mapping where they evaluate the sum (a vertex,
// w = e_i; the centroid, w = 1/3 each), textures sampled at level 0 (a
// point has no footprint), vertex colours interpolated with w.
Coefficients pointCoefficients(const tessera::Scene& scene, const RefTriangle& tri, const D3& w,
                               Unsure& unsure);

// Base-colour alpha at a sample, for alphaMode MASK.
double baseAlpha(const tessera::Scene& scene, const RefTriangle& tri, const D3& w,
                 const SurfaceUv& uv, Unsure& unsure);

}  // namespace reference
