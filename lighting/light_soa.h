// The frame's point, spot and distant lights in the form the SIMD lighting
// kernel broadcasts from: one packed record of kPackedFloats floats per
// light (128 bytes, two cache lines), every field at a fixed offset. One base
// pointer serves every field; 25 separate arrays cost the kernel more
// general registers than it has (measured: more spills, slower).
#pragma once

#include <cstdint>
#include <vector>

#include "lighting/light_terms.h"

namespace tessera {

struct LightSoA {
  enum Kind : uint8_t { kPoint = 0, kSpot = 1, kDistant = 2 };
  enum Field {
    kPx, kPy, kPz,        // position (point, spot)
    kSx, kSy, kSz,        // direction s the light travels (spot, distant)
    kAttA, kAttB, kAttC,  // attenuation
    kInvRange2,           // 1/R^2; 0 without a range
    kRadius2,             // influence radius squared (inf for distant)
    kCosOuter, kInvCone,  // cone = clamp((cos - cos_o) * inv_cone, 0, 1)^2
    kExponent,
    kLdR, kLdG, kLdB, kLsR, kLsG, kLsB, kLaR, kLaG, kLaB,
    kKind,       // Kind as a float
    kHardEdged,  // 1 or 0
    kFieldCount
  };
  static constexpr int kPackedFloats = 32;
  std::vector<float> packed;

  size_t size() const { return packed.size() / kPackedFloats; }
};

LightSoA makeLightSoA(const LightSet& lights);

}  // namespace tessera
