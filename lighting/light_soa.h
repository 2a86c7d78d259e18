// The frame's point, spot and distant lights as structure-of-arrays, the
// form the SIMD lighting kernel broadcasts from. Bytes per light: 24 floats
// = 96 bytes (position, direction, attenuation, range and cone terms, three
// colours) plus the type.
#pragma once

#include <cstdint>
#include <vector>

#include "lighting/light_terms.h"

namespace tessera {

struct LightSoA {
  enum Kind : uint8_t { kPoint = 0, kSpot = 1, kDistant = 2 };
  std::vector<uint8_t> kind;
  std::vector<float> px, py, pz;        // position (point, spot)
  std::vector<float> sx, sy, sz;        // direction s the light travels (spot, distant)
  std::vector<float> att_a, att_b, att_c;
  std::vector<float> inv_range2;        // 1/R^2; 0 without a range
  std::vector<float> radius2;           // influence radius squared (inf for distant)
  std::vector<float> cos_outer, inv_cone;  // cone = clamp((cos - cos_o) * inv_cone, 0, 1)^2
  std::vector<uint8_t> hard_edged;
  std::vector<float> exponent;
  std::vector<float> ld_r, ld_g, ld_b, ls_r, ls_g, ls_b, la_r, la_g, la_b;

  // The same fields packed per light, kPackedFloats floats each: what the
  // kernel broadcasts from. One base pointer serves every field, where 25
  // separate arrays cost the kernel more general registers than it has.
  enum Field {
    kPx, kPy, kPz, kSx, kSy, kSz, kAttA, kAttB, kAttC, kInvRange2, kRadius2, kCosOuter,
    kInvCone, kExponent, kLdR, kLdG, kLdB, kLsR, kLsG, kLsB, kLaR, kLaG, kLaB,
    kKind,       // LightSoA::Kind as a float
    kHardEdged,  // 1 or 0
    kFieldCount
  };
  static constexpr int kPackedFloats = 32;  // 128 bytes: two cache lines
  std::vector<float> packed;

  size_t size() const { return kind.size(); }
};

LightSoA makeLightSoA(const LightSet& lights);

}  // namespace tessera
