// The vector helpers of SHADING.md and the course notes: reflection,
// halfway, refraction (Snell, with total internal reflection) and surface
// normals of a plane, a parametric surface and an implicit surface.
#pragma once

#include <functional>
#include <optional>

#include <tessera/math.h>

namespace tessera {

// r = 2 (l.n) n - l
Vec3 reflect(const Vec3& l, const Vec3& n);

// h = (l + v) / |l + v|; nullopt when l = -v.
std::optional<Vec3> halfway(const Vec3& l, const Vec3& v);

// Transmitted direction for unit l (toward the incoming side) and n on the
// same side as l, eta = eta1 / eta2:
//   t = -eta l + (eta cos_i - sqrt(1 - eta^2 (1 - cos_i^2))) n
// nullopt on total internal reflection (negative radicand).
std::optional<Vec3> refract(const Vec3& l, const Vec3& n, float eta);

// (p2 - p1) x (p3 - p1), not normalized: counter-clockwise is the front.
Vec3 planeNormal(const Vec3& p1, const Vec3& p2, const Vec3& p3);

// dp/du x dp/dv of p(u, v), by central differences of step h.
Vec3 parametricNormal(const std::function<Vec3(float, float)>& p, float u, float v,
                      float h = 1e-3f);

// grad f at p, by central differences of step h (f = 0 is the surface).
Vec3 implicitNormal(const std::function<float(const Vec3&)>& f, const Vec3& p, float h = 1e-3f);

// The notes' parametric unit sphere: (cos u sin v, cos u cos v, sin u).
Vec3 notesSphere(float u, float v);

}  // namespace tessera
