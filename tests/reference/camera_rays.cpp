#include "camera_rays.h"

#include "world_triangles.h"

namespace reference {

Ray RefCamera::ray(double sx, double sy) const {
  const double a = (2.0 * sx / width - 1.0) * half_w;
  const double b = (1.0 - 2.0 * sy / height) * half_h;
  if (ortho) return {eye + a * right + b * up, forward};
  return {eye, glm::normalize(forward + a * right + b * up)};
}

RefCamera makeCamera(const tessera::Scene& scene, int width, int height, bool force_default) {
  RefCamera c;
  c.width = width;
  c.height = height;
  const double aspect = double(width) / double(height);
  if (scene.camera && !force_default) {
    const tessera::Camera& cam = *scene.camera;
    const glm::mat4& m = cam.camera_to_world;
    c.eye = D3(m[3][0], m[3][1], m[3][2]);
    c.right = glm::normalize(D3(m[0][0], m[0][1], m[0][2]));
    c.up = glm::normalize(D3(m[1][0], m[1][1], m[1][2]));
    c.forward = -glm::normalize(D3(m[2][0], m[2][1], m[2][2]));
    c.ortho = cam.projection == tessera::ProjectionType::Orthographic;
    if (c.ortho) {
      c.half_h = cam.ymag;
      c.half_w = cam.ymag * aspect;  // xmag_used = ymag * width / height
    } else {
      c.half_h = std::tan(double(cam.yfov) / 2.0);
      c.half_w = c.half_h * aspect;
    }
    c.znear = cam.znear;
    c.zfar = cam.zfar;
    return c;
  }
  // Default framing: yfov 45 degrees, looking down -Z from
  // centre + (0, 0, r / sin(22.5 degrees)).
  D3 lo(kInf), hi(-kInf);
  for (const RefTriangle& t : worldTriangles(scene)) {
    for (const RefVertex& v : t.v) {
      lo = glm::min(lo, v.p);
      hi = glm::max(hi, v.p);
    }
  }
  D3 centre(0.0);
  double r = 1.0;
  if (lo.x <= hi.x) {
    centre = (lo + hi) / 2.0;
    r = std::max(glm::length(hi - lo) / 2.0, 1e-6);
  }
  const double dist = r / std::sin(kPi / 8.0);
  c.eye = centre + D3(0, 0, dist);
  c.right = D3(1, 0, 0);
  c.up = D3(0, 1, 0);
  c.forward = D3(0, 0, -1);
  c.half_h = std::tan(kPi / 8.0);
  c.half_w = c.half_h * aspect;
  c.znear = std::max((dist - r) / 2.0, dist * 1e-4);
  c.zfar = 1.5 * (dist + r);
  return c;
}

}  // namespace reference
