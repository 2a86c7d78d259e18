#include <tessera/output.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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

namespace {

// The channels of one AOV (the frame's planes), for its EXR part or file.
// `albedo` holds the diffuse coefficients per pixel when the G-buffer keeps
// them in its material table (filled here, on the first albedo AOV); the
// channels point into it, so it must outlive them.
Status aovChannels(const std::filesystem::path& path, Aov aov, const GBuffer& gb,
                   const Plane<float>* light_count, bool half, Plane3& albedo,
                   std::vector<ImageChannel>& out) {
  const ExrPixelType colour = half ? ExrPixelType::Half : ExrPixelType::Float;
  const ExrPixelType exact = ExrPixelType::Float;
  switch (aov) {
    case Aov::Depth:
      out.push_back({"Z", gb.view_depth.data(), exact});
      break;
    case Aov::Normal:
      out.push_back({"N.X", gb.normal.x.data(), colour});
      out.push_back({"N.Y", gb.normal.y.data(), colour});
      out.push_back({"N.Z", gb.normal.z.data(), colour});
      break;
    case Aov::Position:
      out.push_back({"P.X", gb.position.x.data(), exact});
      out.push_back({"P.Y", gb.position.y.data(), exact});
      out.push_back({"P.Z", gb.position.z.data(), exact});
      break;
    case Aov::Albedo: {
      const Plane3* kd = &gb.kd;
      if (gb.kd.x.size() != gb.pixelCount()) {
        if (albedo.x.size() != gb.pixelCount()) albedo = gb.diffusePlane();
        kd = &albedo;
      }
      out.push_back({"albedo.R", kd->x.data(), colour});
      out.push_back({"albedo.G", kd->y.data(), colour});
      out.push_back({"albedo.B", kd->z.data(), colour});
      break;
    }
    case Aov::LightCount:
      if (!light_count || light_count->size() != gb.pixelCount())
        return makeError(ErrorKind::Usage, path.string() +
                                               ": the lightcount AOV needs the frame's light "
                                               "counts (RenderSettings::light_count)");
      out.push_back({"lightcount.Y", light_count->data(), exact});
      break;
  }
  return {};
}

std::string_view aovName(Aov aov) {
  switch (aov) {
    case Aov::Depth: return "z";
    case Aov::Normal: return "normal";
    case Aov::Position: return "position";
    case Aov::Albedo: return "albedo";
    case Aov::LightCount: break;
  }
  return "lightcount";
}

// R, G, B, A of a beauty image, under `prefix` ("" or "phong.").
std::vector<ImageChannel> beautyChannels(const RgbaImage& beauty, const std::string& prefix,
                                         bool half) {
  const ExrPixelType t = half ? ExrPixelType::Half : ExrPixelType::Float;
  return {{prefix + "R", beauty.r.data(), t},
          {prefix + "G", beauty.g.data(), t},
          {prefix + "B", beauty.b.data(), t},
          {prefix + "A", beauty.a.data(), t}};
}

}  // namespace

Status writeFrameExr(const std::filesystem::path& path, const RgbaImage& beauty,
                     const GBuffer& gb, const std::vector<Aov>& aovs,
                     const Plane<float>* light_count,
                     const std::optional<PixelRect>& data_window,
                     const FrameExrOptions& options) {
  std::vector<ImageChannel> channels = beautyChannels(beauty, "", options.half);
  Plane3 albedo;
  for (Aov aov : aovs) {
    if (Status s = aovChannels(path, aov, gb, light_count, options.half, albedo, channels); !s)
      return s;
  }
  if (data_window)
    return writeExr(path, beauty.width, beauty.height, channels, *data_window, options.exr);
  return writeExr(path, beauty.width, beauty.height, channels, options.exr);
}

std::optional<ExrLayout> parseExrLayout(std::string_view name) {
  if (name == "files") return ExrLayout::Files;
  if (name == "parts") return ExrLayout::Parts;
  if (name == "layers") return ExrLayout::Layers;
  return std::nullopt;
}

std::string_view exrLayoutName(ExrLayout layout) {
  switch (layout) {
    case ExrLayout::Files: return "files";
    case ExrLayout::Parts: return "parts";
    case ExrLayout::Layers: break;
  }
  return "layers";
}

std::vector<FrameExrPart> frameExrParts(const std::vector<ShadingVariant>& variants,
                                        const std::vector<Aov>& aovs, ExrLayout layout,
                                        bool half) {
  // Depth, positions and counts stay float (FrameExrOptions::half).
  auto typeOf = [half](const std::string& channel) {
    const bool exact = channel == "Z" || channel.rfind("P.", 0) == 0 || channel == "lightcount.Y";
    return half && !exact ? ExrPixelType::Half : ExrPixelType::Float;
  };
  auto withTypes = [&](FrameExrPart part) {
    for (const std::string& c : part.channels) part.types.push_back(typeOf(c));
    return part;
  };
  if (layout == ExrLayout::Files) return {withTypes({"", frameExrChannels(aovs), {}})};
  std::vector<FrameExrPart> parts;
  const std::vector<std::string> rgba = {"R", "G", "B", "A"};
  FrameExrPart layered;
  for (ShadingVariant v : variants) {
    const std::string name(variantName(v));
    if (layout == ExrLayout::Parts) {
      parts.push_back(withTypes({name, rgba, {}}));
    } else {
      for (const std::string& c : rgba) layered.channels.push_back(name + "." + c);
    }
  }
  for (Aov aov : aovs) {
    std::vector<std::string> names = frameExrChannels({aov});
    names.erase(names.begin(), names.begin() + 4);  // the beauty's R, G, B, A
    if (layout == ExrLayout::Parts) {
      parts.push_back(withTypes({std::string(aovName(aov)), names, {}}));
    } else {
      layered.channels.insert(layered.channels.end(), names.begin(), names.end());
    }
  }
  if (layout == ExrLayout::Layers) parts.push_back(withTypes(std::move(layered)));
  return parts;
}

Status writeFrameExrs(const std::filesystem::path& path, const Frame& frame,
                      const std::vector<Aov>& aovs, ExrLayout layout,
                      const FrameExrOptions& options) {
  if (layout == ExrLayout::Files)
    return makeError(ErrorKind::Usage, path.string() +
                                           ": one file per variant is writeFrameExr's, not "
                                           "writeFrameExrs'");
  if (frame.images.empty())
    return makeError(ErrorKind::Usage, path.string() + ": the frame has no images");
  const GBuffer& gb = frame.gbuffer;
  const int width = frame.images.front().image.width, height = frame.images.front().image.height;
  std::vector<ExrPartChannels> parts;
  for (const VariantImage& vi : frame.images) {
    if (vi.image.width != width || vi.image.height != height)
      return makeError(ErrorKind::Usage, path.string() + ": the variants' images differ in size");
    const std::string name(variantName(vi.variant));
    if (layout == ExrLayout::Parts) {
      parts.push_back({name, beautyChannels(vi.image, "", options.half)});
    } else {
      if (parts.empty()) parts.push_back({"", {}});
      for (ImageChannel& c : beautyChannels(vi.image, name + ".", options.half))
        parts.front().channels.push_back(std::move(c));
    }
  }
  Plane3 albedo;
  for (Aov aov : aovs) {
    std::vector<ImageChannel> channels;
    if (Status s = aovChannels(path, aov, gb, &frame.light_count, options.half, albedo, channels);
        !s)
      return s;
    if (layout == ExrLayout::Parts) {
      parts.push_back({std::string(aovName(aov)), std::move(channels)});
    } else {
      for (ImageChannel& c : channels) parts.front().channels.push_back(std::move(c));
    }
  }
  if (layout == ExrLayout::Layers)
    return writeExr(path, width, height, parts.front().channels, frame.region, options.exr);
  return writeExrParts(path, width, height, parts, frame.region, options.exr);
}

ExrCamera exrCamera(const FrameCamera& camera) {
  ExrCamera c;
  // glTF's view space looks down -z; OpenEXR's camera space down +z.
  Mat4 flip_z(1.0f);
  flip_z[2][2] = -1.0f;
  c.world_to_camera = flip_z * camera.world_to_view;
  // Clip space to homogeneous NDC: x' = (x + w) / 2, y' = (w - y) / 2 (y
  // down), z and w kept; glm's m[column][row].
  Mat4 to_ndc(1.0f);
  to_ndc[0][0] = 0.5f;
  to_ndc[3][0] = 0.5f;
  to_ndc[1][1] = -0.5f;
  to_ndc[3][1] = 0.5f;
  c.world_to_ndc = to_ndc * camera.world_to_clip;
  c.screen_window_center = Vec2(0.0f);
  c.screen_window_width = float(2.0 * camera.half_width);
  if (camera.width > 0 && camera.height > 0 && camera.half_height > 0)
    c.pixel_aspect_ratio = float((camera.half_width / camera.width) /
                                 (camera.half_height / camera.height));
  return c;
}

namespace {

// Floats to 7 significant digits (50 degrees reads 50, not 49.9999962).
std::string number(double v, int digits = 7) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string vec3(const Vec3& p) { return number(p.x) + "," + number(p.y) + "," + number(p.z); }

}  // namespace

std::string renderSettingsText(const RenderSettings& s, int width, int height) {
  std::string variants;
  for (ShadingVariant v : s.variants) {
    if (!variants.empty()) variants += ',';
    variants += variantName(v);
  }
  const ShadingSettings& sh = s.shading;
  std::string out = "size=" + std::to_string(width) + "x" + std::to_string(height);
  out += " shading=" + variants;
  out += std::string(" specular=") + (sh.specular == SpecularModel::BlinnPhong ? "blinn" : "phong");
  out += " blinn_scale=" + number(sh.blinn_scale);
  out += std::string(" ambient=") + (sh.ambient == AmbientMode::OpenGL ? "gl" : "seed");
  out += " culling=" + std::string(cullingName(s.culling));
  out += " lighting_tile=" + std::to_string(s.lighting_tile);
  out += " tile=" + std::to_string(s.tile_size);
  out += " toon_bands=" + std::to_string(sh.toon.bands);
  out += " outline_width=" + std::to_string(sh.toon.outline_width);
  out += " outline_depth=" + number(sh.toon.depth_threshold);
  out += " outline_normal=" + number(sh.toon.normal_threshold);
  out += std::string(" default_lights=") + (s.default_lights ? "1" : "0");
  out += std::string(" default_camera=") + (s.default_camera ? "1" : "0");
  if (s.fov) out += " fov=" + number(double(*s.fov) * 180.0 / kPi);
  if (s.look_from) out += " look_from=" + vec3(*s.look_from);
  if (s.look_at) out += " look_at=" + vec3(*s.look_at);
  out += " time=" + number(s.time, 17);
  return out;
}

ExrAttributes frameExrAttributes(const Frame& frame, const RenderSettings& settings,
                                 const std::string& scene) {
  ExrAttributes a;
  a.camera = exrCamera(frame.camera);
  if (!scene.empty()) a.strings.emplace_back("tessera/scene", scene);
  a.strings.emplace_back("tessera/settings",
                         renderSettingsText(settings, frame.camera.width, frame.camera.height));
  return a;
}

Status writeFramePng(const std::filesystem::path& path, const RgbaImage& beauty,
                     const DisplaySettings& display, const PngWriteOptions& options) {
  return writePng(path, beauty.width, beauty.height, beauty.r.data(), beauty.g.data(),
                  beauty.b.data(), display, options);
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
