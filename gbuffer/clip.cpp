#include "gbuffer/clip.h"

#include "gbuffer/limits.h"

namespace tessera::raster {

ClipPlanes ClipPlanes::forImage(int width, int height) {
  // x_ndc = +-gx lands kGuardBandPixels from the image centre.
  const float gx = 2.0f * kGuardBandPixels / float(width);
  const float gy = 2.0f * kGuardBandPixels / float(height);
  ClipPlanes p;
  p.planes[0] = Vec4(0, 0, -1, 1);   // near: z <= w
  p.planes[1] = Vec4(0, 0, 1, 0);    // far: z >= 0
  p.planes[2] = Vec4(1, 0, 0, gx);   // x >= -gx w
  p.planes[3] = Vec4(-1, 0, 0, gx);  // x <= gx w
  p.planes[4] = Vec4(0, 1, 0, gy);   // y >= -gy w
  p.planes[5] = Vec4(0, -1, 0, gy);  // y <= gy w
  return p;
}

unsigned outcode(const ClipPlanes& planes, const Vec4& v) {
  unsigned code = 0;
  for (int i = 0; i < 6; ++i) {
    if (glm::dot(planes.planes[i], v) < 0.0f) code |= 1u << i;
  }
  return code;
}

int clipTriangle(const ClipPlanes& planes, const Vec4 in[3], Vec4 out[kMaxClippedVertices]) {
  const glm::dvec4 d[3] = {glm::dvec4(in[0]), glm::dvec4(in[1]), glm::dvec4(in[2])};
  return clipTriangle(planes, d, out);
}

int clipTriangle(const ClipPlanes& planes, const glm::dvec4 in[3],
                 Vec4 out[kMaxClippedVertices]) {
  // Work in double: clipping is rare, and the intersection points of long
  // triangles (vertices 1e6 away) then stay on the original plane.
  glm::dvec4 buf_a[kMaxClippedVertices + 1], buf_b[kMaxClippedVertices + 1];
  glm::dvec4* src = buf_a;
  glm::dvec4* dst = buf_b;
  int n = 3;
  for (int i = 0; i < 3; ++i) src[i] = in[i];
  for (int p = 0; p < 6 && n > 0; ++p) {
    const glm::dvec4 plane(planes.planes[p]);
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const glm::dvec4& a = src[i];
      const glm::dvec4& b = src[(i + 1) % n];
      const double da = glm::dot(plane, a), db = glm::dot(plane, b);
      if (da >= 0.0) dst[m++] = a;
      if ((da >= 0.0) != (db >= 0.0)) {
        const double t = da / (da - db);
        dst[m++] = a + t * (b - a);
      }
    }
    n = m;
    std::swap(src, dst);
  }
  for (int i = 0; i < n; ++i) out[i] = Vec4(src[i]);
  return n;
}

}  // namespace tessera::raster
