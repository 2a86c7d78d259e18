#include "lighting/light_soa.h"

#include <algorithm>
#include <cmath>

namespace tessera {

LightSoA makeLightSoA(const LightSet& set) {
  LightSoA s;
  for (const PreparedLight& l : set.lights) {
    s.kind.push_back(l.type == LightType::Distant ? LightSoA::kDistant
                     : l.type == LightType::Spot  ? LightSoA::kSpot
                                                  : LightSoA::kPoint);
    s.px.push_back(l.position.x);
    s.py.push_back(l.position.y);
    s.pz.push_back(l.position.z);
    s.sx.push_back(l.direction.x);
    s.sy.push_back(l.direction.y);
    s.sz.push_back(l.direction.z);
    s.att_a.push_back(l.attenuation.x);
    s.att_b.push_back(l.attenuation.y);
    s.att_c.push_back(l.attenuation.z);
    s.inv_range2.push_back(std::isfinite(l.range) ? 1.0f / (l.range * l.range) : 0.0f);
    s.radius2.push_back(l.type == LightType::Distant ? kInfinity : l.radius * l.radius);
    s.cos_outer.push_back(l.cos_outer);
    s.inv_cone.push_back(l.hard_edged ? 0.0f : 1.0f / (l.cos_inner - l.cos_outer));
    s.hard_edged.push_back(l.hard_edged ? 1 : 0);
    s.exponent.push_back(l.spot_exponent);
    s.ld_r.push_back(l.diffuse.x);
    s.ld_g.push_back(l.diffuse.y);
    s.ld_b.push_back(l.diffuse.z);
    s.ls_r.push_back(l.specular.x);
    s.ls_g.push_back(l.specular.y);
    s.ls_b.push_back(l.specular.z);
    s.la_r.push_back(l.ambient.x);
    s.la_g.push_back(l.ambient.y);
    s.la_b.push_back(l.ambient.z);
  }
  s.packed.assign(s.size() * LightSoA::kPackedFloats, 0.0f);
  for (size_t j = 0; j < s.size(); ++j) {
    float* p = &s.packed[j * LightSoA::kPackedFloats];
    const float fields[LightSoA::kFieldCount] = {
        s.px[j],    s.py[j],         s.pz[j],      s.sx[j],       s.sy[j],
        s.sz[j],    s.att_a[j],      s.att_b[j],   s.att_c[j],    s.inv_range2[j],
        s.radius2[j], s.cos_outer[j], s.inv_cone[j], s.exponent[j], s.ld_r[j],
        s.ld_g[j],  s.ld_b[j],       s.ls_r[j],    s.ls_g[j],     s.ls_b[j],
        s.la_r[j],  s.la_g[j],       s.la_b[j],    float(s.kind[j]), float(s.hard_edged[j])};
    std::copy(fields, fields + LightSoA::kFieldCount, p);
  }
  return s;
}

}  // namespace tessera
