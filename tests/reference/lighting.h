// The lighting sum of docs/shading-model.md, section 3, in double:
//
//   I = ke + ka La_scene + sum_i ka La_i A_i
//         + sum_i f_att(d_i) spot_i (kd Ld_i D_i + ks Ls_i S_i)
//
// with distance attenuation and the range window (2.1, 2.2), the influence
// radius (2.3), the spot factor (2.4), Lambert diffuse, Phong or
// Blinn-Phong specular, the seed and OpenGL ambient modes, and the toon
// variant's quantized factors (5.4).
#pragma once

#include <vector>

#include <tessera/light.h>

#include "materials.h"

namespace reference {

struct LightingOptions {
  bool blinn = false;
  double blinn_scale = 4.0;
  bool gl_ambient = false;
  bool toon = false;  // quantize D into bands and threshold S at 0.5
  int toon_bands = 4;
};

struct RefLight {
  tessera::LightType type;
  D3 la, ld, ls, q, s;  // colours, position, unit travel direction
  D3 att;               // (a, b, c)
  double range = kInf;  // R
  double cos_inner = 1, cos_outer = 0, exponent = 0;
  bool hard = false;    // theta_i >= theta_o
  double radius = kInf; // influence radius r_inf
};

struct LightRig {
  D3 ambient;  // La_scene plus every ambient light (and, in seed mode, every light's La)
  std::vector<RefLight> lights;  // distant, point, spot
};

// The scene's lights (or the default rig when it has none and no ambient,
// if default_lights) for a camera with these axes.
LightRig makeRig(const tessera::Scene& scene, bool gl_ambient, bool default_lights,
                 const D3& forward, const D3& up, const D3& right);

// The influence radius of section 2.3.
double influenceRadius(const RefLight& l);

// I(p) for the unit normal n and unit view vector v.
D3 shade(const D3& p, const D3& n, const D3& v, const Coefficients& k, const LightRig& rig,
         const LightingOptions& o, Unsure& unsure);

}  // namespace reference
