// A light source as docs/shading-model.md defines it: three RGB colours (ambient,
// diffuse, specular, the notes' 3x3 light matrix) plus per-type data.
// The maths on lights (attenuation, spot factor, influence radius) lives in
// lighting/light_terms.h.
#pragma once

#include <string>

#include <tessera/math.h>

namespace tessera {

enum class LightType { Ambient, Distant, Point, Spot };

struct Light {
  std::string name;
  LightType type = LightType::Point;
  Vec3 ambient{0.0f};   // La
  Vec3 diffuse{1.0f};   // Ld
  Vec3 specular{1.0f};  // Ls
  Vec3 position{0.0f};  // q, world space (point, spot)
  Vec3 direction{0.0f, 0.0f, -1.0f};  // s: unit direction the light travels (distant, spot)
  Vec3 attenuation{1.0f, 0.0f, 0.0f};  // (a, b, c) of 1/(a + b d + c d^2)
  float range = kInfinity;  // R; infinity when the light has no range
  float inner_cone = 0.0f;  // theta_i, radians (spot)
  float outer_cone = kPi / 4.0f;  // theta_o, radians (spot)
  float spot_exponent = 0.0f;  // e (spot)
};

}  // namespace tessera
