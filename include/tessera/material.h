// A surface's Phong coefficients (docs/shading-model.md "Inputs at a surface point").
// Materials come from a glTF file's extras.phong or its metallic-roughness
// mapping (docs/scene-conventions.md), or are built in code.
//
// ambient .. shininess are the coefficients of the untextured surface. A
// material with textures (or drawn with vertex colours) also keeps the
// metallic-roughness inputs, so the resolve stage can redo the mapping per
// pixel with the sampled values; the coefficients extras.phong fixed stay
// as they are (phong_fixed).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include <tessera/math.h>
#include <tessera/texture.h>

namespace tessera {

enum class AlphaMode { Opaque, Mask, Blend };

// Which coefficients extras.phong set: those are not re-mapped per pixel.
enum PhongField : uint8_t {
  kPhongAmbient = 1,
  kPhongDiffuse = 2,
  kPhongSpecular = 4,
  kPhongShininess = 8,
  kPhongEmission = 16,
};

struct Material {
  std::string name;
  Vec3 ambient{0.0f};   // ka
  Vec3 diffuse{0.0f};   // kd
  Vec3 specular{0.0f};  // ks
  Vec3 emission{0.0f};  // ke (emissiveFactor x KHR_materials_emissive_strength)
  float shininess = 1.0f;  // alpha, >= 0
  bool double_sided = false;  // false: back faces culled; true: lit two-sided
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;

  // The metallic-roughness inputs (glTF's factors, linear).
  Vec4 base_color{1.0f};  // baseColorFactor, alpha included
  float metallic = 1.0f, roughness = 1.0f;
  uint8_t phong_fixed = 0;  // PhongField bits
  TextureRef base_color_texture;          // sRGB, x base_color
  TextureRef metallic_roughness_texture;  // linear: B metallic, G roughness
  TextureRef emissive_texture;            // sRGB, x emission
  TextureRef normal_texture;              // linear, tangent space
  float normal_scale = 1.0f;              // normalTexture.scale

  bool textured() const {
    return base_color_texture.valid() || metallic_roughness_texture.valid() ||
           emissive_texture.valid() || normal_texture.valid();
  }
};

// docs/scene-conventions.md's mapping from base colour B, metallic m and roughness rho.
struct PhongCoefficients {
  Vec3 ka, kd, ks;
  float shininess;
};
inline PhongCoefficients mapMetallicRoughness(Vec3 base, float metallic, float roughness) {
  // The factors are defined on [0, 1]; outside it the mapping gives negative
  // coefficients.
  const float m = std::clamp(metallic, 0.0f, 1.0f);
  const float rho = std::clamp(roughness, 0.0f, 1.0f);
  const float rho4 = rho * rho * rho * rho;
  PhongCoefficients c;
  c.kd = base * (1.0f - m);
  c.ks = glm::mix(Vec3(0.04f), base, m);
  // ka = B, not kd: ambient light stands in for the surroundings, which a
  // metal reflects in its base colour too (docs/scene-conventions.md "Materials").
  c.ka = base;
  // rho = 0 would divide by zero; the clamp's upper end is the limit.
  c.shininess = rho4 > 0.0f ? std::clamp(2.0f / rho4 - 2.0f, 1.0f, 2048.0f) : 2048.0f;
  return c;
}

// A plain Phong material, for scenes built in code.
inline Material phongMaterial(Vec3 diffuse, Vec3 specular, float shininess,
                              Vec3 ambient = Vec3(0.0f), Vec3 emission = Vec3(0.0f)) {
  Material m;
  m.diffuse = diffuse;
  m.specular = specular;
  m.shininess = shininess;
  m.ambient = ambient;
  m.emission = emission;
  m.phong_fixed = kPhongAmbient | kPhongDiffuse | kPhongSpecular | kPhongShininess | kPhongEmission;
  return m;
}

}  // namespace tessera
