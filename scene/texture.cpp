#include "scene/texture_sampling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tessera {
namespace {

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float linearToSrgb(float c) {
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

std::array<float, 256> makeSrgbTable() {
  std::array<float, 256> t{};
  for (int i = 0; i < 256; ++i) t[size_t(i)] = srgbToLinear(float(i) / 255.0f);
  return t;
}

uint8_t quantize(float v) { return uint8_t(std::clamp(std::lround(v * 255.0f), 0L, 255L)); }

// One level down: each texel averages the 2x2 (or, at an odd edge, 2x1,
// 1x2) block above it. sRGB colour averages in linear light, alpha and
// linear data as they are.
void downsampleRows(const uint8_t* src, int sw, int sh, uint8_t* dst, int dw, int y_begin,
                    int y_end, bool srgb, const float* table) {
  for (int y = y_begin; y < y_end; ++y) {
    const int y0 = std::min(2 * y, sh - 1), y1 = std::min(2 * y + 1, sh - 1);
    for (int x = 0; x < dw; ++x) {
      const int x0 = std::min(2 * x, sw - 1), x1 = std::min(2 * x + 1, sw - 1);
      const uint8_t* p[4] = {src + (size_t(y0) * sw + x0) * 4, src + (size_t(y0) * sw + x1) * 4,
                             src + (size_t(y1) * sw + x0) * 4, src + (size_t(y1) * sw + x1) * 4};
      uint8_t* out = dst + (size_t(y) * dw + x) * 4;
      for (int c = 0; c < 4; ++c) {
        float sum = 0.0f;
        for (const uint8_t* q : p) sum += (srgb && c < 3) ? table[q[c]] : float(q[c]) / 255.0f;
        const float mean = 0.25f * sum;
        out[c] = quantize((srgb && c < 3) ? linearToSrgb(mean) : mean);
      }
    }
  }
}

// Rows in parallel where there are enough texels (each output texel is its
// own; the result does not depend on the split): a 2048^2 sRGB level took
// ~40 ms on one thread, mostly the per-channel pow and round.
void downsample(const uint8_t* src, int sw, int sh, uint8_t* dst, int dw, int dh, bool srgb,
                const float* table) {
  constexpr int kParallelTexels = 1 << 16;
  if (int64_t(dw) * dh < kParallelTexels) {
    downsampleRows(src, sw, sh, dst, dw, 0, dh, srgb, table);
    return;
  }
  const int grain = std::max(1, kParallelTexels / 8 / dw);
  tbb::parallel_for(tbb::blocked_range<int>(0, dh, grain), [&](const tbb::blocked_range<int>& r) {
    downsampleRows(src, sw, sh, dst, dw, r.begin(), r.end(), srgb, table);
  });
}

// Reserves the texel storage and asks for transparent huge pages before it
// is first touched: sampling walks texel rows a page apart (a 1024-texel
// RGBA8 row is 4 KiB), and with 4 KiB pages nearly every bilinear lookup
// was a TLB miss. A hint only: without THP the pages are ordinary ones.
void reserveTexels(std::vector<uint8_t>& texels, size_t bytes) {
  texels.reserve(bytes);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHugePage = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(texels.data()) + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(texels.data()) + bytes) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
  texels.resize(bytes);
}

}  // namespace

const std::array<float, 256> kSrgbToLinear = makeSrgbTable();

uint64_t textureBytes(int width, int height) {
  uint64_t bytes = 0;
  uint64_t w = uint64_t(std::max(width, 1)), h = uint64_t(std::max(height, 1));
  while (true) {
    bytes += w * h * 4;
    if (w == 1 && h == 1) break;
    w = std::max<uint64_t>(1, w / 2);
    h = std::max<uint64_t>(1, h / 2);
  }
  return bytes;
}

Texture makeTexture(const uint8_t* rgba, int width, int height, ColorSpace color_space,
                    std::string name) {
  Texture t;
  t.name = std::move(name);
  t.color_space = color_space;
  reserveTexels(t.texels, size_t(textureBytes(width, height)));
  int w = width, h = height;
  size_t offset = 0;
  while (true) {
    t.levels.push_back(MipLevel{w, h, offset});
    offset += size_t(w) * size_t(h) * 4;
    if (w == 1 && h == 1) break;
    w = std::max(1, w / 2);
    h = std::max(1, h / 2);
  }
  std::copy_n(rgba, size_t(width) * size_t(height) * 4, t.texels.data());
  for (size_t i = 1; i < t.levels.size(); ++i) {
    const MipLevel& a = t.levels[i - 1];
    const MipLevel& b = t.levels[i];
    downsample(t.texels.data() + a.offset, a.width, a.height, t.texels.data() + b.offset,
               b.width, b.height, color_space == ColorSpace::Srgb, kSrgbToLinear.data());
  }
  return t;
}

TextureSlot makeTextureSlot(const TextureRef& ref,
                            const std::vector<std::shared_ptr<const Texture>>& textures) {
  TextureSlot slot;
  if (ref.texture < 0 || size_t(ref.texture) >= textures.size() || !textures[size_t(ref.texture)] ||
      textures[size_t(ref.texture)]->levels.empty())
    return slot;
  slot.texture = textures[size_t(ref.texture)].get();
  slot.sampler = ref.sampler;
  slot.texcoord = ref.texcoord;
  const Texture& t = *slot.texture;
  slot.simd = t.levels.size() <= size_t(TextureSlot::kSimdLevels) && t.texels.size() < (size_t(1) << 31);
  if (slot.simd) {
    for (size_t i = 0; i < size_t(TextureSlot::kSimdLevels); ++i) {
      const MipLevel& l = t.levels[std::min(i, t.levels.size() - 1)];  // past the last: the last
      slot.level_width[i] = l.width;
      slot.level_height[i] = l.height;
      slot.level_offset[i] = int32_t(l.offset);
    }
  }
  if (!ref.transform.identity()) {
    // T * R * S as KHR_texture_transform writes it (its rotation matrix is
    // [cos sin; -sin cos] acting on column vectors).
    const float c = std::cos(ref.transform.rotation), s = std::sin(ref.transform.rotation);
    const Vec2 k = ref.transform.scale, o = ref.transform.offset;
    slot.transformed = true;
    const float m[6] = {c * k.x, s * k.y, o.x, -s * k.x, c * k.y, o.y};
    std::copy(m, m + 6, slot.m);
  }
  return slot;
}

}  // namespace tessera
