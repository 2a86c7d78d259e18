// Textures: decoded images with their mip chains and glTF samplers (the
// sampling itself is the resolve stage's, scene/texture_sampling.h).
//
// A Texture is one image in one colour space, RGBA8, with every mip level
// built once when it is made (box filter, in linear space for sRGB images)
// and shared between the materials that use it (Scene::textures holds
// shared pointers, so copying a Scene copies no texels).
//
// Bytes per texel: 4 (RGBA8) plus a third for the mip chain. DamagedHelmet's
// five 2048x2048 images take 5 x 22 MB.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <tessera/math.h>

namespace tessera {

// glTF sampler wrap modes (10497, 33071, 33648).
enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
enum class Filter : uint8_t { Nearest, Linear };
enum class ColorSpace : uint8_t { Linear, Srgb };

struct Sampler {
  Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
  Filter mag = Filter::Linear;
  Filter min = Filter::Linear;  // within a level
  bool mipmaps = true;          // glTF's *_MIPMAP_* filters (and an absent minFilter)
  Filter mip = Filter::Linear;  // between levels, when mipmaps
};

// KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv.
struct UvTransform {
  Vec2 offset{0.0f};
  float rotation = 0.0f;  // radians, counter-clockwise in UV space
  Vec2 scale{1.0f};
  bool identity() const { return offset == Vec2(0.0f) && rotation == 0.0f && scale == Vec2(1.0f); }
};

struct MipLevel {
  int width = 0, height = 0;
  size_t offset = 0;  // into Texture::texels, in bytes
};

struct Texture {
  std::string name;
  ColorSpace color_space = ColorSpace::Linear;
  std::vector<MipLevel> levels;  // level 0 is the image; each halves down to 1x1
  std::vector<uint8_t> texels;   // RGBA8, all levels, row 0 at the top (glTF's v = 0)

  int width() const { return levels.empty() ? 0 : levels[0].width; }
  int height() const { return levels.empty() ? 0 : levels[0].height; }
  const uint8_t* level(size_t i) const { return texels.data() + levels[i].offset; }
};

// Builds the texture and its whole mip chain from width x height RGBA8
// texels (row 0 at the top).
Texture makeTexture(const uint8_t* rgba, int width, int height, ColorSpace color_space,
                    std::string name = {});

// Bytes makeTexture will hold for an image of this size (budget checks).
uint64_t textureBytes(int width, int height);

// A material's reference to a texture (scene-level, by index).
struct TextureRef {
  int32_t texture = -1;  // index into Scene::textures; -1: none
  uint8_t texcoord = 0;  // TEXCOORD_n
  Sampler sampler;
  UvTransform transform;
  bool valid() const { return texture >= 0; }
};

}  // namespace tessera
