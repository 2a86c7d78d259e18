#include <tessera/output.h>

#include <algorithm>
#include <cmath>

#include <tessera/image_output.h>

namespace tessera {

std::optional<Aov> parseAov(std::string_view name) {
  if (name == "z") return Aov::Depth;
  if (name == "normal") return Aov::Normal;
  if (name == "position") return Aov::Position;
  if (name == "albedo") return Aov::Albedo;
  if (name == "lightcount") return Aov::LightCount;
  return std::nullopt;
}

std::vector<std::string> frameExrChannels(const std::vector<Aov>& aovs) {
  std::vector<std::string> names = {"R", "G", "B", "A"};
  for (Aov aov : aovs) {
    switch (aov) {
      case Aov::Depth: names.insert(names.end(), {"Z"}); break;
      case Aov::Normal: names.insert(names.end(), {"N.X", "N.Y", "N.Z"}); break;
      case Aov::Position: names.insert(names.end(), {"P.X", "P.Y", "P.Z"}); break;
      case Aov::Albedo: names.insert(names.end(), {"albedo.R", "albedo.G", "albedo.B"}); break;
      case Aov::LightCount: names.insert(names.end(), {"lightcount.Y"}); break;
    }
  }
  return names;
}

Status writeFrameExr(const std::filesystem::path& path, const RgbaImage& beauty,
                     const GBuffer& gb, const std::vector<Aov>& aovs,
                     const Plane<float>* light_count,
                     const std::optional<PixelRect>& data_window) {
  std::vector<ImageChannel> channels = {
      {"R", beauty.r.data()}, {"G", beauty.g.data()}, {"B", beauty.b.data()},
      {"A", beauty.a.data()}};
  for (Aov aov : aovs) {
    switch (aov) {
      case Aov::Depth:
        channels.push_back({"Z", gb.view_depth.data()});
        break;
      case Aov::Normal:
        channels.push_back({"N.X", gb.normal.x.data()});
        channels.push_back({"N.Y", gb.normal.y.data()});
        channels.push_back({"N.Z", gb.normal.z.data()});
        break;
      case Aov::Position:
        channels.push_back({"P.X", gb.position.x.data()});
        channels.push_back({"P.Y", gb.position.y.data()});
        channels.push_back({"P.Z", gb.position.z.data()});
        break;
      case Aov::Albedo:
        channels.push_back({"albedo.R", gb.kd.x.data()});
        channels.push_back({"albedo.G", gb.kd.y.data()});
        channels.push_back({"albedo.B", gb.kd.z.data()});
        break;
      case Aov::LightCount:
        if (!light_count || light_count->size() != gb.pixelCount())
          return makeError(ErrorKind::Usage, path.string() +
                                                 ": the lightcount AOV needs the frame's light "
                                                 "counts (RenderSettings::light_count)");
        channels.push_back({"lightcount.Y", light_count->data()});
        break;
    }
  }
  if (data_window) return writeExr(path, beauty.width, beauty.height, channels, *data_window);
  return writeExr(path, beauty.width, beauty.height, channels);
}

Status writeFramePng(const std::filesystem::path& path, const RgbaImage& beauty,
                     const DisplaySettings& display) {
  return writePng(path, beauty.width, beauty.height, beauty.r.data(), beauty.g.data(),
                  beauty.b.data(), display);
}

Vec3 heatmapColour(float t) {
  // Piecewise-linear ramp through dark blue, cyan, green, yellow and red.
  static const Vec3 kStops[] = {{0.05f, 0.05f, 0.45f}, {0.0f, 0.75f, 0.9f}, {0.1f, 0.8f, 0.2f},
                                {1.0f, 0.9f, 0.0f},   {0.85f, 0.0f, 0.0f}};
  constexpr int kSegments = 4;
  const float x = std::clamp(t, 0.0f, 1.0f) * kSegments;
  const int i = std::min(int(x), kSegments - 1);
  return glm::mix(kStops[i], kStops[i + 1], x - float(i));
}

Status writeHeatmapPng(const std::filesystem::path& path, const GBuffer& gb,
                       const Plane<float>& light_count, float max_count) {
  if (light_count.size() != gb.pixelCount())
    return makeError(ErrorKind::Usage, path.string() + ": no light counts to draw");
  float top = max_count;
  if (!(top > 0.0f)) {
    for (float c : light_count) top = std::max(top, c);
  }
  RgbaImage img(gb.width, gb.height);
  for (size_t p = 0; p < gb.pixelCount(); ++p) {
    if (!isCovered(gb.visibility[p]) || light_count[p] <= 0.0f) continue;
    // 1 light maps to the bottom of the ramp, top lights to the top.
    const float t = top > 1.0f ? (light_count[p] - 1.0f) / (top - 1.0f) : 1.0f;
    const Vec3 c = heatmapColour(t);
    // writePng encodes linear values as sRGB: hand it the linear values of
    // these display colours so the file shows them exactly.
    img.r[p] = srgbToLinear(c.x);
    img.g[p] = srgbToLinear(c.y);
    img.b[p] = srgbToLinear(c.z);
  }
  // No tone mapping: the ramp's colours must come out as they are.
  DisplaySettings exact;
  exact.tonemap = Tonemap::None;
  return writePng(path, img.width, img.height, img.r.data(), img.g.data(), img.b.data(), exact);
}

}  // namespace tessera
