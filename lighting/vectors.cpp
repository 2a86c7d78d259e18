#include "lighting/vectors.h"

#include <cmath>

namespace tessera {

Vec3 reflect(const Vec3& l, const Vec3& n) { return 2.0f * glm::dot(l, n) * n - l; }

std::optional<Vec3> halfway(const Vec3& l, const Vec3& v) {
  const Vec3 s = l + v;
  const float len = glm::length(s);
  if (!(len > 0.0f)) return std::nullopt;
  return s / len;
}

std::optional<Vec3> refract(const Vec3& l, const Vec3& n, float eta) {
  const float cos_i = glm::dot(n, l);
  const float radicand = 1.0f - eta * eta * (1.0f - cos_i * cos_i);
  if (radicand < 0.0f) return std::nullopt;
  return -eta * l + (eta * cos_i - std::sqrt(radicand)) * n;
}

Vec3 planeNormal(const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  return glm::cross(p2 - p1, p3 - p1);
}

Vec3 parametricNormal(const std::function<Vec3(float, float)>& p, float u, float v, float h) {
  const Vec3 du = (p(u + h, v) - p(u - h, v)) / (2.0f * h);
  const Vec3 dv = (p(u, v + h) - p(u, v - h)) / (2.0f * h);
  return glm::cross(du, dv);
}

Vec3 implicitNormal(const std::function<float(const Vec3&)>& f, const Vec3& p, float h) {
  const Vec3 ex(h, 0, 0), ey(0, h, 0), ez(0, 0, h);
  return Vec3(f(p + ex) - f(p - ex), f(p + ey) - f(p - ey), f(p + ez) - f(p - ez)) / (2.0f * h);
}

Vec3 notesSphere(float u, float v) {
  return Vec3(std::cos(u) * std::sin(v), std::cos(u) * std::cos(v), std::sin(u));
}

}  // namespace tessera
