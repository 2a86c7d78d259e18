// The choices the shading model (docs/shading-model.md) leaves to the
// caller: specular model, the ambient convention, the shading variants and
// their parameters, and how lights are culled.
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

// Light culling (the lighting pass's light lists):
//   None      every light in every tile
//   Tiles     per screen tile, by each light's screen bound and the tile's depth range
//   Clusters  as Tiles, and by the depth slices the tile's surfaces occupy
// Every mode gives the same image; they differ in speed only.
enum class CullingMode { None, Tiles, Clusters };

std::string_view cullingName(CullingMode mode);
std::optional<CullingMode> parseCulling(std::string_view name);

std::string_view variantName(ShadingVariant v);
std::optional<ShadingVariant> parseVariant(std::string_view name);

}  // namespace tessera
