#include "lighting/light_soa.h"

#include <algorithm>
#include <cmath>

namespace tessera {

LightSoA makeLightSoA(const LightSet& set) {
  LightSoA s;
  s.packed.assign(set.lights.size() * LightSoA::kPackedFloats, 0.0f);
  for (size_t j = 0; j < set.lights.size(); ++j) {
    const PreparedLight& l = set.lights[j];
    const bool distant = l.type == LightType::Distant;
    const LightSoA::Kind kind = distant                        ? LightSoA::kDistant
                                : l.type == LightType::Spot   ? LightSoA::kSpot
                                                              : LightSoA::kPoint;
    const float fields[LightSoA::kFieldCount] = {
        l.position.x, l.position.y, l.position.z,
        l.direction.x, l.direction.y, l.direction.z,
        l.attenuation.x, l.attenuation.y, l.attenuation.z,
        std::isfinite(l.range) ? 1.0f / (l.range * l.range) : 0.0f,
        distant ? kInfinity : l.radius * l.radius,
        l.cos_outer, l.hard_edged ? 0.0f : 1.0f / (l.cos_inner - l.cos_outer),
        l.spot_exponent,
        l.diffuse.x, l.diffuse.y, l.diffuse.z,
        l.specular.x, l.specular.y, l.specular.z,
        l.ambient.x, l.ambient.y, l.ambient.z,
        float(kind), l.hard_edged ? 1.0f : 0.0f};
    std::copy(fields, fields + LightSoA::kFieldCount, &s.packed[j * LightSoA::kPackedFloats]);
  }
  return s;
}

}  // namespace tessera
