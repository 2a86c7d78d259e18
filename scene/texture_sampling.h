// Texture sampling as the resolve stage does it per pixel: a TextureSlot
// (the texture's pointer and its sampler's few bytes, resolved per material
// once per frame) and plain inline filtering over it: no virtual call or map
// look-up per pixel. Sampling returns linear RGBA floats: sRGB texels are
// decoded through a 256-entry table before filtering, as GPUs do.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <tessera/math.h>
#include <tessera/texture.h>

namespace tessera {

// What sampling needs, resolved once per frame (gbuffer/frame_geometry).
struct TextureSlot {
  const Texture* texture = nullptr;  // null: no texture
  Sampler sampler;
  uint8_t texcoord = 0;
  bool transformed = false;
  float m[6] = {1, 0, 0, 0, 1, 0};  // uv' = (m0 u + m1 v + m2, m3 u + m4 v + m5)
  // The levels as the SIMD sampler (gbuffer/resolve_avx512.cpp) indexes
  // them, one 32-bit lane per level: width, height and byte offset into
  // Texture::texels. simd: the chain fits (at most kSimdLevels levels,
  // texels addressable by int32); otherwise the scalar sampler runs.
  static constexpr int kSimdLevels = 16;
  bool simd = false;
  int32_t level_width[kSimdLevels] = {}, level_height[kSimdLevels] = {}, level_offset[kSimdLevels] = {};
};

TextureSlot makeTextureSlot(const TextureRef& ref, const std::vector<std::shared_ptr<const Texture>>& textures);

// sRGB -> linear for each 8-bit code.
extern const std::array<float, 256> kSrgbToLinear;

namespace texture_detail {

inline int wrapIndex(int i, int n, Wrap w) {
  if (unsigned(i) < unsigned(n)) return i;  // inside: every mode keeps it (no division)
  switch (w) {
    case Wrap::ClampToEdge: return i < 0 ? 0 : (i >= n ? n - 1 : i);
    case Wrap::MirroredRepeat: {
      const int period = 2 * n;
      int k = i % period;
      if (k < 0) k += period;
      return k < n ? k : period - 1 - k;
    }
    case Wrap::Repeat:
    default: {
      int k = i % n;
      return k < 0 ? k + n : k;
    }
  }
}

// Texel coordinates stay in int range for any finite uv: a texture coordinate
// beyond this many periods is reduced modulo the wrap's period first.
inline float reduce(float t, Wrap w) {
  constexpr float kLimit = 1 << 20;
  if (!(std::fabs(t) < kLimit)) {
    if (!std::isfinite(t)) return 0.0f;
    if (w == Wrap::ClampToEdge) return t < 0.0f ? 0.0f : 1.0f;
    return std::fmod(t, 2.0f);  // the mirror's period is 2
  }
  return t;
}

inline Vec4 fetch(const Texture& t, const uint8_t* texels, int w, int x, int y) {
  const uint8_t* p = texels + (size_t(y) * size_t(w) + size_t(x)) * 4;
  if (t.color_space == ColorSpace::Srgb)
    return Vec4(kSrgbToLinear[p[0]], kSrgbToLinear[p[1]], kSrgbToLinear[p[2]], p[3] * (1.0f / 255));
  return Vec4(p[0], p[1], p[2], p[3]) * (1.0f / 255.0f);
}

inline Vec4 sampleLevel(const Texture& t, size_t level, Filter filter, const Sampler& s, float u,
                        float v) {
  const MipLevel& l = t.levels[level];
  const uint8_t* texels = t.level(level);
  u = reduce(u, s.wrap_s);
  v = reduce(v, s.wrap_t);
  if (filter == Filter::Nearest) {
    const int x = wrapIndex(int(std::floor(u * float(l.width))), l.width, s.wrap_s);
    const int y = wrapIndex(int(std::floor(v * float(l.height))), l.height, s.wrap_t);
    return fetch(t, texels, l.width, x, y);
  }
  const float fx = u * float(l.width) - 0.5f, fy = v * float(l.height) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float ax = fx - x0f, ay = fy - y0f;
  const int x0 = int(x0f), y0 = int(y0f);
  const int xa = wrapIndex(x0, l.width, s.wrap_s), xb = wrapIndex(x0 + 1, l.width, s.wrap_s);
  const int ya = wrapIndex(y0, l.height, s.wrap_t), yb = wrapIndex(y0 + 1, l.height, s.wrap_t);
  const Vec4 top = glm::mix(fetch(t, texels, l.width, xa, ya), fetch(t, texels, l.width, xb, ya), ax);
  const Vec4 bottom =
      glm::mix(fetch(t, texels, l.width, xa, yb), fetch(t, texels, l.width, xb, yb), ax);
  return glm::mix(top, bottom, ay);
}

}  // namespace texture_detail

// Linear RGBA at uv (already transformed) with the screen-space derivatives
// duv/dx and duv/dy choosing the level: lod = log2 of the longer footprint
// side in texels (the GL specification's rho). lod <= 0 magnifies.
inline Vec4 sampleTexture(const Texture& t, const Sampler& s, Vec2 uv, Vec2 dx, Vec2 dy) {
  using namespace texture_detail;
  const float w = float(t.levels[0].width), h = float(t.levels[0].height);
  const float rx = dx.x * w, ry = dx.y * h, qx = dy.x * w, qy = dy.y * h;
  const float rho2 = std::fmax(rx * rx + ry * ry, qx * qx + qy * qy);
  // rho <= 1 (rho2 <= 1): magnification. NaN derivatives magnify too.
  if (!(rho2 > 1.0f)) return sampleLevel(t, 0, s.mag, s, uv.x, uv.y);
  if (!s.mipmaps || t.levels.size() == 1) return sampleLevel(t, 0, s.min, s, uv.x, uv.y);
  const float max_level = float(t.levels.size() - 1);
  const float lod = std::fmin(0.5f * std::log2(rho2), max_level);
  if (s.mip == Filter::Nearest) {
    const size_t level = size_t(std::floor(lod + 0.5f));
    return sampleLevel(t, level, s.min, s, uv.x, uv.y);
  }
  const size_t l0 = size_t(lod);
  const float f = lod - float(l0);
  const Vec4 a = sampleLevel(t, l0, s.min, s, uv.x, uv.y);
  if (f <= 0.0f || l0 + 1 >= t.levels.size()) return a;
  return glm::mix(a, sampleLevel(t, l0 + 1, s.min, s, uv.x, uv.y), f);
}

// Applies the slot's transform to uv and its derivatives, then samples.
inline Vec4 sampleSlot(const TextureSlot& slot, Vec2 uv, Vec2 dx, Vec2 dy) {
  if (slot.transformed) {
    const float* m = slot.m;
    uv = Vec2(m[0] * uv.x + m[1] * uv.y + m[2], m[3] * uv.x + m[4] * uv.y + m[5]);
    dx = Vec2(m[0] * dx.x + m[1] * dx.y, m[3] * dx.x + m[4] * dx.y);
    dy = Vec2(m[0] * dy.x + m[1] * dy.y, m[3] * dy.x + m[4] * dy.y);
  }
  return sampleTexture(*slot.texture, slot.sampler, uv, dx, dy);
}

}  // namespace tessera
