// The display transform's tone-mapping operators (SHADING.md "Output";
// docs/shading-model.md 7.4), in double precision, on exposed linear RGB.
// The PNG writer applies them; they are here on their own so tests can
// check each against its formula.
#pragma once

#include <tessera/image_output.h>
#include <tessera/math.h>

namespace tessera {

// Khronos PBR Neutral's published constants.
inline constexpr double kNeutralStartCompression = 0.8 - 0.04;  // Ks
inline constexpr double kNeutralDesaturation = 0.15;            // Kd

// Each operator maps a non-negative, finite linear colour into [0, 1].
// (displayColor below makes any input so.)
glm::dvec3 tonemapNone(glm::dvec3 c);      // clamp to [0, 1]
glm::dvec3 tonemapNeutral(glm::dvec3 c);   // Khronos PBR Neutral, identity below Ks
glm::dvec3 tonemapReinhard(glm::dvec3 c);  // c / (1 + c) per channel
glm::dvec3 tonemapAces(glm::dvec3 c);      // Narkowicz 2015 fit, per channel
glm::dvec3 applyTonemap(Tonemap op, glm::dvec3 c);

// Steps 1 and 2 of the display transform for one pixel: linear * scale
// (scale = 2^exposure), then the operator. Negative and NaN channels count
// as 0, huge and infinite ones as 1e30 (white under every operator), so the
// result is always in [0, 1].
glm::dvec3 displayColor(Tonemap op, double scale, float r, float g, float b);

}  // namespace tessera
