// Tone mapping and automatic exposure (SHADING.md "Output").

#include "output/tonemap.h"

#include <algorithm>
#include <cmath>

#include <tessera/output.h>

namespace tessera {
namespace {

// Beyond this every operator's output is 1 to within 1e-29; it keeps
// infinities out of the arithmetic (inf * 0 in the neutral operator's blend).
constexpr double kLargest = 1e30;

double finiteNonNegative(double x) {
  if (!(x > 0.0)) return 0.0;  // negatives and NaN
  return std::min(x, kLargest);
}

}  // namespace

glm::dvec3 tonemapNone(glm::dvec3 c) { return glm::clamp(c, 0.0, 1.0); }

glm::dvec3 tonemapNeutral(glm::dvec3 c) {
  // Khronos PBR Neutral without its F90 offset: SHADING.md asks for the
  // identity below the start of compression (Phong has no Fresnel term for
  // the offset to cancel).
  constexpr double ks = kNeutralStartCompression;
  constexpr double kd = kNeutralDesaturation;
  const double peak = std::max({c.x, c.y, c.z});
  if (peak <= ks) return c;
  const double new_peak = 1.0 - (1.0 - ks) * (1.0 - ks) / (peak + 1.0 - 2.0 * ks);
  const double g = 1.0 / (kd * (peak - new_peak) + 1.0);
  const glm::dvec3 out = c * (new_peak / peak) * g + glm::dvec3(new_peak) * (1.0 - g);
  return glm::clamp(out, 0.0, 1.0);
}

glm::dvec3 tonemapReinhard(glm::dvec3 c) { return c / (1.0 + c); }

glm::dvec3 tonemapAces(glm::dvec3 c) {
  const glm::dvec3 out = c * (2.51 * c + 0.03) / (c * (2.43 * c + 0.59) + 0.14);
  return glm::clamp(out, 0.0, 1.0);
}

glm::dvec3 applyTonemap(Tonemap op, glm::dvec3 c) {
  switch (op) {
    case Tonemap::None:
      return tonemapNone(c);
    case Tonemap::Neutral:
      return tonemapNeutral(c);
    case Tonemap::Reinhard:
      return tonemapReinhard(c);
    case Tonemap::Aces:
      return tonemapAces(c);
  }
  return tonemapNone(c);
}

glm::dvec3 displayColor(Tonemap op, double scale, float r, float g, float b) {
  const glm::dvec3 exposed(finiteNonNegative(double(r) * scale),
                           finiteNonNegative(double(g) * scale),
                           finiteNonNegative(double(b) * scale));
  return applyTonemap(op, exposed);
}

std::optional<Tonemap> parseTonemap(std::string_view name) {
  if (name == "none") return Tonemap::None;
  if (name == "neutral") return Tonemap::Neutral;
  if (name == "reinhard") return Tonemap::Reinhard;
  if (name == "aces") return Tonemap::Aces;
  return std::nullopt;
}

std::string_view tonemapName(Tonemap op) {
  switch (op) {
    case Tonemap::None:
      return "none";
    case Tonemap::Neutral:
      return "neutral";
    case Tonemap::Reinhard:
      return "reinhard";
    case Tonemap::Aces:
      return "aces";
  }
  return "none";
}

float autoExposure(const RgbaImage& image) {
  const size_t n = size_t(image.width) * size_t(image.height);
  if (image.r.size() < n || image.g.size() < n || image.b.size() < n || image.a.size() < n)
    return 0.0f;
  double sum = 0.0;
  size_t count = 0;
  for (size_t p = 0; p < n; ++p) {
    if (!(image.a[p] > 0.0f)) continue;  // background
    const double y = 0.2126 * double(image.r[p]) + 0.7152 * double(image.g[p]) +
                     0.0722 * double(image.b[p]);
    if (!std::isfinite(y)) continue;  // no meaningful average with it
    sum += std::log(std::max(y, 0.0) + 1e-4);
    ++count;
  }
  if (count == 0) return 0.0f;
  const double log_average = std::exp(sum / double(count));
  return static_cast<float>(std::log2(0.18 / log_average));
}

}  // namespace tessera
