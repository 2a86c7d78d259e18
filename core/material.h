// A surface's Phong coefficients (SHADING.md "Inputs at a surface point").
// Materials come from a glTF file's extras.phong or its metallic-roughness
// mapping (SCENES.md), or are built in code.
#pragma once

#include <string>

#include "core/math.h"

namespace tessera {

enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
  std::string name;
  Vec3 ambient{0.0f};   // ka
  Vec3 diffuse{0.0f};   // kd
  Vec3 specular{0.0f};  // ks
  Vec3 emission{0.0f};  // ke
  float shininess = 1.0f;  // alpha, >= 0
  bool double_sided = false;  // false: back faces culled; true: lit two-sided
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;
};

// A plain Phong material, for scenes built in code.
inline Material phongMaterial(Vec3 diffuse, Vec3 specular, float shininess,
                              Vec3 ambient = Vec3(0.0f), Vec3 emission = Vec3(0.0f)) {
  Material m;
  m.diffuse = diffuse;
  m.specular = specular;
  m.shininess = shininess;
  m.ambient = ambient;
  m.emission = emission;
  return m;
}

}  // namespace tessera
