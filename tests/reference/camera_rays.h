// Primary rays: the camera of scene-conventions.md ("Cameras") fixed to an
// image size, in double. Pixel (x, y) has its sample at (x + 1/2, y + 1/2),
// row 0 at the top; the projection keeps yfov (ymag) and takes the image's
// aspect ratio. A scene without a camera gets the default framing.
#pragma once

#include <tessera/scene.h>

#include "ref_math.h"

namespace reference {

struct Ray {
  D3 origin, dir;  // dir unit
};

struct RefCamera {
  bool ortho = false;
  int width = 0, height = 0;
  D3 eye, right, up, forward;
  double half_w = 1, half_h = 1;  // image plane half extents: at distance 1 (perspective) or world units
  double znear = 0.1, zfar = kInf;

  // The ray through screen point (sx, sy) in pixels (a pixel centre is x + 0.5).
  Ray ray(double sx, double sy) const;
  // v of the shading model: toward the eye, or -forward for orthographic.
  D3 viewDir(const D3& p) const { return ortho ? -forward : glm::normalize(eye - p); }
  double viewDepth(const D3& p) const { return glm::dot(p - eye, forward); }
};

// The scene's camera, or the default framing (no camera, or force_default)
// computed from the world-space bounding box of the drawn vertices.
RefCamera makeCamera(const tessera::Scene& scene, int width, int height, bool force_default);

}  // namespace reference
