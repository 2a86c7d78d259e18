// A slow, obviously correct renderer for whole-frame comparisons: per pixel,
// the ray through the pixel centre (camera_rays.h) against every triangle
// (intersect.h, nearest hit, an exact tie keeps the earlier triangle in draw
// order, back faces of single-sided materials culled, hits outside
// [znear, zfar] dropped, MASK fragments below the cutoff discarded), the
// attributes interpolated with the hit's barycentric weights (exact for
// perspective and orthographic cameras), the material mapping
// (materials.h) and the lighting sum (lighting.h), and the variants
// (variants.h). Nothing here calls Tessera; see ref_math.h.
//
// Pixels whose coverage a float rasterizer may rightly decide otherwise
// (the centre within 1/32 px of a triangle edge, an alpha within rounding of
// the cutoff) are `ambiguous`; colours that rest on a threshold within
// rounding are `unsure` per variant. Comparisons skip both and bound their
// number.
#pragma once

#include <vector>

#include <tessera/scene.h>

#include "lighting.h"
#include "variants.h"

namespace reference {

enum class Variant { Phong, Gouraud, Flat, Toon };

struct RefSettings {
  int width = 160, height = 90;
  std::vector<Variant> variants{Variant::Phong};
  bool blinn = false;
  double blinn_scale = 4.0;
  bool gl_ambient = false;
  int toon_bands = 4;
  OutlineOptions outline;
  bool default_lights = true;
  bool default_camera = false;
};

struct RefPixel {
  bool covered = false;
  bool ambiguous = false;
  bool back = false;     // a back face (of a double-sided material) is drawn
  int triangle = -1;     // index in draw order
  D3 position, normal;   // normal: unit, flipped toward the viewer on a back face
  double view_depth = kInf;
  Coefficients k;        // textured, as Phong and toon use them
  bool material_unsure = false;
};

struct RefImage {
  Variant variant;
  std::vector<D3> rgb;
  std::vector<char> unsure;
};

struct RefFrame {
  int width = 0, height = 0;
  RefCamera camera;
  std::vector<RefPixel> px;
  std::vector<RefImage> images;  // in the order of RefSettings::variants
  const RefImage& image(Variant v) const;
};

RefFrame renderReference(const tessera::Scene& scene, const RefSettings& settings);

}  // namespace reference
