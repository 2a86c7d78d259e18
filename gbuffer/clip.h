// Clipping in homogeneous clip space (core/frame_camera.h's reversed-Z
// convention), Sutherland-Hodgman against the near and far planes and the
// four guard-band planes (gbuffer/limits.h). Clipping to the guard band
// rather than the viewport keeps most triangles unclipped while bounding
// every coordinate the fixed-point setup sees.
#pragma once

#include <tessera/math.h>

namespace tessera::raster {

// A triangle clipped by six planes has at most 3 + 6 vertices.
inline constexpr int kMaxClippedVertices = 9;

struct ClipPlanes {
  Vec4 planes[6];  // inside where dot(plane, v) >= 0
  static ClipPlanes forImage(int width, int height);
};

enum class ClipResult { Inside, Outside, Clipped };

// Bit i set when the vertex lies outside plane i.
unsigned outcode(const ClipPlanes& planes, const Vec4& v);

// outcode() for ClipPlanes::forImage's planes, whose guard-band terms are
// gx = planes[2].w and gy = planes[4].w, without the loop: the binner's
// per-vertex test. glm's dot is (p.x v.x + p.y v.y) + (p.z v.z + p.w v.w);
// with the planes' zero and unit coefficients each sum below is that dot
// exactly (adding a zero changes no value, and the sign of a zero result
// does not change "< 0"), so the bits equal outcode()'s for finite v.
inline unsigned imageOutcode(float gx, float gy, const Vec4& v) {
  const float gxw = gx * v.w, gyw = gy * v.w;
  return unsigned(v.w - v.z < 0.0f) | unsigned(v.z < 0.0f) << 1 |
         unsigned(v.x + gxw < 0.0f) << 2 | unsigned(gxw - v.x < 0.0f) << 3 |
         unsigned(v.y + gyw < 0.0f) << 4 | unsigned(gyw - v.y < 0.0f) << 5;
}

// Clips a triangle; writes the polygon (a convex fan, in order) to out and
// returns its vertex count (0 when nothing is left). The double version is
// what the binner uses; its inputs should be computed in double too.
int clipTriangle(const ClipPlanes& planes, const glm::dvec4 in[3],
                 Vec4 out[kMaxClippedVertices]);
int clipTriangle(const ClipPlanes& planes, const Vec4 in[3], Vec4 out[kMaxClippedVertices]);

}  // namespace tessera::raster
