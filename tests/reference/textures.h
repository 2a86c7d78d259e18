// Texture sampling from scene-conventions.md ("Textures"): the texture
// transform, wrap modes, nearest and bilinear lookups, the level of detail
// from the UV footprint of one pixel step, and trilinear blending between
// the mip levels the scene's Texture holds. sRGB texels are decoded with the
// exact curve before filtering; linear ones read code / 255.
#pragma once

#include <tessera/texture.h>

#include "ref_math.h"

namespace reference {

// The UVs of one texcoord set at a sample and one pixel step away in x and y.
struct Footprint {
  D2 uv, uv_x, uv_y;
};

// KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv.
D2 transformUv(const tessera::UvTransform& t, const D2& uv);

// RGBA, linear, of `tex` sampled as `ref` says at the footprint.
// unsure: set when a nearest lookup falls within rounding of a texel edge.
D4 sampleTexture(const tessera::Texture& tex, const tessera::TextureRef& ref,
                 const Footprint& fp, Unsure& unsure);

// The sRGB decoding curve (IEC 61966-2-1).
double srgbToLinear(double encoded);

}  // namespace reference
