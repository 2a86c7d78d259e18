#include "lighting.h"

namespace reference {

double influenceRadius(const RefLight& l) {
  const double m = std::max({l.ld.x, l.ld.y, l.ld.z, l.ls.x, l.ls.y, l.ls.z});
  const double a = l.att.x, b = l.att.y, c = l.att.z;
  const double T = 1024.0 * m;
  double r;
  if (m <= 0.0 || a >= T) r = 0.0;
  else if (c > 0.0) r = (-b + std::sqrt(b * b + 4.0 * c * (T - a))) / (2.0 * c);
  else if (b > 0.0) r = (T - a) / b;
  else r = kInf;
  return std::min(r, l.range);
}

LightRig makeRig(const tessera::Scene& scene, bool gl_ambient, bool default_lights, const D3& forward,
                 const D3& up, const D3& right) {
  LightRig rig;
  rig.ambient = d3(scene.ambient);
  if (scene.lights.empty() && scene.ambient == glm::vec3(0.0f) && default_lights) {
    // The default rig: ambient 0.1 and a white distant light over the
    // viewer's shoulder, s = normalize(f - 0.5 u + 0.25 r).
    rig.ambient = D3(0.1);
    RefLight d;
    d.type = tessera::LightType::Distant;
    d.la = D3(0.0);
    d.ld = d.ls = D3(1.0);
    d.s = glm::normalize(forward - 0.5 * up + 0.25 * right);
    rig.lights.push_back(d);
    return rig;
  }
  for (const tessera::Light& in : scene.lights) {
    if (in.type == tessera::LightType::Ambient) {
      rig.ambient += d3(in.ambient);
      continue;
    }
    RefLight l;
    l.type = in.type;
    l.la = d3(in.ambient);
    l.ld = d3(in.diffuse);
    l.ls = d3(in.specular);
    l.q = d3(in.position);
    l.s = glm::normalize(d3(in.direction));
    l.att = d3(in.attenuation);
    l.range = in.range;
    l.cos_inner = std::cos(double(in.inner_cone));
    l.cos_outer = std::cos(double(in.outer_cone));
    l.hard = in.inner_cone >= in.outer_cone;
    l.exponent = in.spot_exponent;
    if (l.type != tessera::LightType::Distant) l.radius = influenceRadius(l);
    // Seed mode: A_i = 1, every light's ambient term is one constant.
    // OpenGL mode: a distant light's A_i is 1 too.
    if (!gl_ambient || l.type == tessera::LightType::Distant) rig.ambient += l.la;
    rig.lights.push_back(l);
  }
  return rig;
}

namespace {

double power(double base, double e) { return e == 0.0 ? 1.0 : std::pow(base, e); }  // 0^0 = 1

double toonDiffuse(double d, int bands, Unsure& unsure) {
  if (d <= 0.0) return 0.0;
  if (d >= 1.0) return 1.0;
  if (bands == 1) return 1.0;
  unsure.near(d * bands, std::round(d * bands), 1e-4);
  return std::min(std::floor(d * bands), double(bands - 1)) / double(bands - 1);
}

}  // namespace

D3 shade(const D3& p, const D3& n, const D3& v, const Coefficients& k, const LightRig& rig,
         const LightingOptions& o, Unsure& unsure) {
  D3 sum = k.ke + k.ka * rig.ambient;
  for (const RefLight& light : rig.lights) {
    D3 l;
    double weight = 1.0;  // f_att * spot
    if (light.type == tessera::LightType::Distant) {
      l = -light.s;
    } else {
      const double d = glm::length(light.q - p);
      unsure.near(d, light.radius, 1e-4, 0.0);
      if (!(d < light.radius)) continue;  // past the influence radius: nothing, ambient included
      l = (light.q - p) / d;
      double window = 1.0;
      if (std::isfinite(light.range)) {
        const double x = d / light.range;
        window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
        window *= window;
      }
      weight = window / (light.att.x + light.att.y * d + light.att.z * d * d);
      if (light.type == tessera::LightType::Spot) {
        const double cos_t = glm::dot(-l, light.s);
        double cone;
        if (!light.hard) {
          const double t = clamp((cos_t - light.cos_outer) / (light.cos_inner - light.cos_outer), 0.0, 1.0);
          cone = t * t;
        } else {
          unsure.near(cos_t, light.cos_outer, 1e-5);
          cone = cos_t >= light.cos_outer ? 1.0 : 0.0;
        }
        weight *= cone * power(std::max(cos_t, 0.0), light.exponent);
      }
      if (o.gl_ambient) sum += weight * k.ka * light.la;
    }
    const double ln = glm::dot(l, n);
    double D = std::max(ln, 0.0), S = 0.0;
    if (ln > 0.0) {
      if (!o.blinn) {
        const D3 r = 2.0 * ln * n - l;
        S = power(std::max(glm::dot(r, v), 0.0), k.shininess);
      } else {
        const D3 hv = l + v;
        const double len = glm::length(hv);
        if (len > 0.0) S = power(std::max(glm::dot(n, hv / len), 0.0), o.blinn_scale * k.shininess);
      }
    }
    // S jumps to 0 where l.n crosses 0; a pixel that close to it is unsure
    // when its specular would show.
    if (std::abs(ln) < 1e-5 && weight * glm::length(k.ks * light.ls) > 1e-4) unsure.set = true;
    if (o.toon) {
      D = toonDiffuse(D, o.toon_bands, unsure);
      if (ln > 0.0) unsure.near(S, 0.5, 1e-3);
      S = S >= 0.5 ? 1.0 : 0.0;
    }
    sum += weight * (k.kd * light.ld * D + k.ks * light.ls * S);
  }
  return sum;
}

}  // namespace reference
