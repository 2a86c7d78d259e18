#include "intersect.h"

namespace reference {

bool intersect(const Ray& ray, const RefTriangle& tri, Hit& hit) {
  // Cheap rejection by the bounding sphere: no hit can lie outside it.
  const D3 oc = tri.centre - ray.origin;
  const double along = glm::dot(oc, ray.dir);
  const double off2 = glm::dot(oc, oc) - along * along;
  if (off2 > tri.radius * tri.radius) return false;

  // Woop et al.: shear the triangle so the ray is the +z axis, then the 2D
  // edge functions U, V, W decide coverage with no epsilon.
  const D3& d = ray.dir;
  int kz = 0;
  if (std::abs(d.y) > std::abs(d[kz])) kz = 1;
  if (std::abs(d.z) > std::abs(d[kz])) kz = 2;
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (d[kz] < 0.0) std::swap(kx, ky);
  const double sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = 1.0 / d[kz];
  const D3 a = tri.v[0].p - ray.origin, b = tri.v[1].p - ray.origin, c = tri.v[2].p - ray.origin;
  const double ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
  const double bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
  const double cx = c[kx] - sx * c[kz], cy = c[ky] - sy * c[kz];
  const double u = cx * by - cy * bx;
  const double v = ax * cy - ay * cx;
  const double w = bx * ay - by * ax;
  if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return false;
  const double det = u + v + w;
  if (det == 0.0) return false;
  const double t = (u * sz * a[kz] + v * sz * b[kz] + w * sz * c[kz]) / det;
  if (!(t > 0.0)) return false;
  hit.t = t;
  hit.w = D3(u, v, w) / det;
  return true;
}

bool planeWeights(const Ray& ray, const RefTriangle& tri, D3& w) {
  const D3 e1 = tri.v[1].p - tri.v[0].p, e2 = tri.v[2].p - tri.v[0].p;
  const D3 pv = glm::cross(ray.dir, e2);
  const double det = glm::dot(e1, pv);
  if (det == 0.0) return false;
  const D3 tv = ray.origin - tri.v[0].p;
  const double w1 = glm::dot(tv, pv) / det;
  const double w2 = glm::dot(ray.dir, glm::cross(tv, e1)) / det;
  w = D3(1.0 - w1 - w2, w1, w2);
  return std::isfinite(w1) && std::isfinite(w2);
}

D3 faceNormal(const RefTriangle& tri) {
  return glm::normalize(glm::cross(tri.v[1].p - tri.v[0].p, tri.v[2].p - tri.v[0].p));
}

}  // namespace reference
