// Double-precision vocabulary of the reference renderer: GLM's double
// vectors (the public math aliases), conversions from the scene's floats,
// and the "unsure" record every stage adds to.
//
// The reference renderer (tests/reference/) is written from
// docs/shading-model.md and docs/scene-conventions.md alone. It reads the
// scene types (<tessera/scene.h> and what it includes) as data and calls no
// library function: no projection, rasterization, light term, material
// mapping or texture sampling of Tessera's. Everything is computed in double.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>

namespace reference {

using D2 = glm::dvec2;
using D3 = glm::dvec3;
using D4 = glm::dvec4;

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.14159265358979323846;

inline D2 d2(const glm::vec2& v) { return D2(v.x, v.y); }
inline D3 d3(const glm::vec3& v) { return D3(v.x, v.y, v.z); }
inline D4 d4(const glm::vec4& v) { return D4(v.x, v.y, v.z, v.w); }

inline double clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

// Where a result depends on which side of a threshold a quantity falls (a
// hard spot edge, a toon band, the outline tests, the influence radius, a
// nearest-filter texel boundary, the alpha cutoff), a float renderer and this
// one may rightly land on different sides when the quantity is within
// rounding of the threshold. Such pixels are marked unsure and left out of
// the comparison (the tests bound how many there may be).
struct Unsure {
  bool set = false;
  // value is within rel * max(|threshold|, floor) of threshold
  void near(double value, double threshold, double rel, double floor = 1.0) {
    if (std::abs(value - threshold) <= rel * std::max(std::abs(threshold), floor)) set = true;
  }
};

}  // namespace reference
