#include "textures.h"

namespace reference {

double srgbToLinear(double x) {
  return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
}

D2 transformUv(const tessera::UvTransform& t, const D2& uv) {
  const double c = std::cos(double(t.rotation)), s = std::sin(double(t.rotation));
  const double sx = t.scale.x, sy = t.scale.y;
  return D2(c * sx * uv.x + s * sy * uv.y + t.offset.x, -s * sx * uv.x + c * sy * uv.y + t.offset.y);
}

namespace {

long long wrap(long long i, int n, tessera::Wrap mode) {
  switch (mode) {
    case tessera::Wrap::ClampToEdge: return std::min<long long>(std::max<long long>(i, 0), n - 1);
    case tessera::Wrap::MirroredRepeat: {
      long long k = ((i % (2 * n)) + 2 * n) % (2 * n);
      return k < n ? k : 2 * n - 1 - k;
    }
    case tessera::Wrap::Repeat:
    default: return ((i % n) + n) % n;
  }
}

D4 texel(const tessera::Texture& tex, size_t level, long long x, long long y) {
  const tessera::MipLevel& l = tex.levels[level];
  const uint8_t* p = tex.level(level) + (size_t(y) * size_t(l.width) + size_t(x)) * 4;
  D4 c(p[0] / 255.0, p[1] / 255.0, p[2] / 255.0, p[3] / 255.0);
  if (tex.color_space == tessera::ColorSpace::Srgb) {
    for (int k = 0; k < 3; ++k) c[k] = srgbToLinear(c[k]);
  }
  return c;
}

D4 lookup(const tessera::Texture& tex, const tessera::Sampler& s, size_t level, tessera::Filter f,
          const D2& uv, Unsure& unsure) {
  const int w = tex.levels[level].width, h = tex.levels[level].height;
  if (f == tessera::Filter::Nearest) {
    const double x = uv.x * w, y = uv.y * h;
    unsure.near(x, std::round(x), 1e-4);
    unsure.near(y, std::round(y), 1e-4);
    return texel(tex, level, wrap((long long)std::floor(x), w, s.wrap_s),
                 wrap((long long)std::floor(y), h, s.wrap_t));
  }
  // Bilinear: texel centres at half-integers.
  const double x = uv.x * w - 0.5, y = uv.y * h - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y);
  const double fx = x - x0, fy = y - y0;
  const long long i0 = wrap((long long)x0, w, s.wrap_s), i1 = wrap((long long)x0 + 1, w, s.wrap_s);
  const long long j0 = wrap((long long)y0, h, s.wrap_t), j1 = wrap((long long)y0 + 1, h, s.wrap_t);
  return (1 - fy) * ((1 - fx) * texel(tex, level, i0, j0) + fx * texel(tex, level, i1, j0)) +
         fy * ((1 - fx) * texel(tex, level, i0, j1) + fx * texel(tex, level, i1, j1));
}

}  // namespace

D4 sampleTexture(const tessera::Texture& tex, const tessera::TextureRef& ref, const Footprint& fp,
                 Unsure& unsure) {
  const tessera::Sampler& s = ref.sampler;
  const D2 uv = transformUv(ref.transform, fp.uv);
  const D2 dx = transformUv(ref.transform, fp.uv_x) - uv;
  const D2 dy = transformUv(ref.transform, fp.uv_y) - uv;
  const double w = tex.width(), h = tex.height();
  const double rho = std::max(glm::length(D2(dx.x * w, dx.y * h)), glm::length(D2(dy.x * w, dy.y * h)));
  if (!(rho > 1.0)) return lookup(tex, s, 0, s.mag, uv, unsure);
  if (!s.mipmaps) return lookup(tex, s, 0, s.min, uv, unsure);
  const double last = double(tex.levels.size() - 1);
  const double lod = std::min(std::log2(rho), last);
  if (s.mip == tessera::Filter::Nearest) {
    unsure.near(lod - std::floor(lod), 0.5, 1e-4);
    return lookup(tex, s, size_t(std::floor(lod + 0.5)), s.min, uv, unsure);
  }
  const size_t l0 = size_t(std::floor(lod));
  const size_t l1 = std::min(l0 + 1, tex.levels.size() - 1);
  const double f = lod - std::floor(lod);
  return (1 - f) * lookup(tex, s, l0, s.min, uv, unsure) + f * lookup(tex, s, l1, s.min, uv, unsure);
}

}  // namespace reference
