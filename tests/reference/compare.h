// Whole-frame comparison of a Tessera frame with the reference renderer's:
// coverage and the back-face bit at every pixel the reference is sure of,
// the G-buffer planes and every variant's image within stated tolerances.
// The tolerances (see Tolerances) are the float renderer's error bounds, not
// fitted to its output.
#pragma once

#include <string>

#include <tessera/renderer.h>

#include "reference_renderer.h"

namespace reference {

struct Tolerances {
  // Positions and view depth: the README's promise, within 1e-6 of the view
  // distance; 4e-6 leaves room for the float vertex transform (positions
  // near 5 units rounded to 2^-21 each, 1e-7 relative per operation).
  double position = 4e-6;
  // Shading normals: float interpolation and normalization of unit vectors,
  // a few ulps of 1 (6e-8) per operation.
  double normal = 2e-5;
  // ka, kd, ks, ke: products of float factors and (bilinear) texels,
  // relative, plus an absolute floor for values near zero.
  double coefficient = 2e-5;
  // Colours: relative to the value, plus an absolute floor. The float
  // kernel's powers are within 1e-5 relative (docs/shading-model.md), and a
  // specular power alpha amplifies the relative error of its float base
  // (normals and directions, ~1e-6) by alpha: the scenes' largest exponent
  // is 64 (Blinn-Phong: 3 x 64), so 1e-6 * 192 ~ 2e-4. The floor 1e-4 is
  // 1/40 of an 8-bit display step.
  double colour_rel = 3e-4;
  double colour_abs = 1e-4;
  // At most this share of the image may be left out as ambiguous coverage
  // or unsure colour, and at least this share must be covered and compared.
  // (Ambiguous pixels line every silhouette, about 1% of these images; a
  // toon outline of width w is unsure next to each of them, about 8% at w = 2.)
  double max_skipped = 0.1;
  double min_compared = 0.25;
};

// Checks everything with gtest EXPECTs; `what` names the case in messages.
void compareFrames(const tessera::Frame& lib, const RefFrame& ref, const Tolerances& tol,
                   const std::string& what);

// The library's settings for the same frame as `s` (default culling, tiles).
tessera::RenderSettings librarySettings(const RefSettings& s);

// Renders with both and compares: the whole-frame check of one case.
void renderAndCompare(const tessera::Scene& scene, const RefSettings& s, const Tolerances& tol,
                      const std::string& what);

}  // namespace reference
