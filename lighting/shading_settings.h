// The choices SHADING.md leaves to the caller: specular model, the ambient
// convention, the shading variants and their parameters.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tessera {

enum class SpecularModel { Phong, BlinnPhong };

// Seed: a light's ambient term is unattenuated (A_i = 1), as in the notes.
// OpenGL: A_i = f_att * spot, as the fixed-function pipeline does.
enum class AmbientMode { Seed, OpenGL };

enum class ShadingVariant { Phong, Gouraud, Flat, Toon };

struct ToonSettings {
  int bands = 4;                     // diffuse levels
  float specular_threshold = 0.5f;   // specular factor >= this is full, else none
  int outline_width = 1;             // pixels; 0 draws no outlines
  float depth_threshold = 0.05f;     // relative view-depth jump between neighbours
  float normal_threshold = 0.5f;     // outline where dot(n_a, n_b) < this
};

struct ShadingSettings {
  SpecularModel specular = SpecularModel::Phong;
  float blinn_scale = 4.0f;  // alpha' = k alpha (the notes: 2 psi = phi)
  AmbientMode ambient = AmbientMode::Seed;
  ToonSettings toon;
};

std::string_view variantName(ShadingVariant v);
std::optional<ShadingVariant> parseVariant(std::string_view name);

}  // namespace tessera
