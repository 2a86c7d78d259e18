// A rendered frame to files: the EXR (beauty R,G,B,A plus the AOVs asked
// for) and the PNG display image.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <tessera/error.h>
#include <tessera/image.h>
#include <tessera/math.h>
#include <tessera/gbuffer.h>
#include <tessera/image_output.h>
#include <tessera/renderer.h>
#include <tessera/frame_camera.h>

namespace tessera {

// EXR channel groups besides the beauty:
//   Depth    Z                 view-space depth (-z_view), +inf on background
//   Normal   N.X N.Y N.Z       world-space shading normal
//   Position P.X P.Y P.Z       world-space position
//   Albedo   albedo.R/G/B      kd
//   LightCount lightcount.Y    lights evaluated per pixel (Frame::light_count)
enum class Aov { Depth, Normal, Position, Albedo, LightCount };

// z, normal, position, albedo, lightcount
std::optional<Aov> parseAov(std::string_view name);

// How writeFrameExr and writeFrameExrs store a frame: the EXR options
// (compression, threads, header attributes) and `half`: the colour channels
// (R, G, B, A, albedo.*) and the normals (N.*) as half floats. Z, P.* and
// lightcount.Y stay 32-bit float (half would round depth and positions to
// 11 bits and counts above 2048).
struct FrameExrOptions {
  ExrWriteOptions exr;
  bool half = false;
};

// light_count is needed (non-empty) when aovs holds Aov::LightCount.
// With `data_window` (a region of the frame, Frame::region) only its pixels
// are stored: the EXR's data window is the region, its display window the
// whole frame.
Status writeFrameExr(const std::filesystem::path& path, const RgbaImage& beauty,
                     const GBuffer& gbuffer, const std::vector<Aov>& aovs,
                     const Plane<float>* light_count = nullptr,
                     const std::optional<PixelRect>& data_window = std::nullopt,
                     const FrameExrOptions& options = {});

// The channel names writeFrameExr writes for `aovs`, in its order: R, G, B,
// A, then each AOV's.
std::vector<std::string> frameExrChannels(const std::vector<Aov>& aovs);

// How a frame with several variants goes to EXR files (--exr-layout):
//   Files   one file per variant, each with the AOVs (writeFrameExr)
//   Parts   one multi-part file: a part per variant named after it
//           ("phong": R, G, B, A), then a part per AOV named after it
//           ("z": Z, "normal": N.X, N.Y, N.Z, ...), each stored once
//   Layers  one single-part file: "<variant>.R", ".G", ".B", ".A" per
//           variant, then the AOVs' channels once
enum class ExrLayout { Files, Parts, Layers };
std::optional<ExrLayout> parseExrLayout(std::string_view name);  // files, parts, layers
std::string_view exrLayoutName(ExrLayout layout);

// The parts (name, channel names and their types) writeFrameExrs writes
// for `variants` and `aovs` in `layout` (with FrameExrOptions::half =
// `half`), in its order; Files and Layers give one part with an empty name
// (Files: frameExrChannels, which every variant's file holds).
struct FrameExrPart {
  std::string name;
  std::vector<std::string> channels;
  std::vector<ExrPixelType> types;  // one per channel
};
std::vector<FrameExrPart> frameExrParts(const std::vector<ShadingVariant>& variants,
                                        const std::vector<Aov>& aovs, ExrLayout layout,
                                        bool half = false);

// Every variant of `frame` and the AOVs into the one file of `layout`
// (Parts or Layers; Files is a usage error: use writeFrameExr per variant).
// The data window is frame.region, the display window the whole frame.
Status writeFrameExrs(const std::filesystem::path& path, const Frame& frame,
                      const std::vector<Aov>& aovs, ExrLayout layout,
                      const FrameExrOptions& options = {});

// The frame camera as OpenEXR's standard attributes (see ExrCamera in
// <tessera/image_output.h>): worldToCamera is glTF's view matrix with z
// negated; worldToNDC maps the image to [0, 1]^2 (y down) after the
// perspective divide; the screen window is the image plane at distance 1
// (perspective) or in world units (orthographic), centred on the axis.
ExrCamera exrCamera(const FrameCamera& camera);

// The settings that shape a frame's image, as "key=value" pairs separated
// by spaces: size, shading (the variants), specular, blinn_scale, ambient,
// culling, lighting_tile, tile, toon_bands, outline_width, outline_depth,
// outline_normal, default_lights, default_camera, then fov, look_from and
// look_at when set, and time. Not the region, the threads or the memory
// budget: the parts of a frame (--region) say the same as the whole frame.
std::string renderSettingsText(const RenderSettings& settings, int width, int height);

// The header attributes of a rendered frame's EXRs, as `tessera render`
// writes them: the camera (exrCamera), "tessera/scene" (the scene file as
// given, when not empty) and "tessera/settings" (renderSettingsText).
ExrAttributes frameExrAttributes(const Frame& frame, const RenderSettings& settings,
                                 const std::string& scene);

// The light-count heat map every tiled-shading paper shows: black where
// nothing is drawn, then dark blue (1 light) through green and yellow to red
// at `max_count` (0: the frame's maximum) and beyond.
Status writeHeatmapPng(const std::filesystem::path& path, const GBuffer& gbuffer,
                       const Plane<float>& light_count, float max_count = 0.0f);

// The heat map's colour for t in [0, 1], display (sRGB) values in [0, 1].
Vec3 heatmapColour(float t);

// Checks that `path` could be written, by making (and removing) the
// temporary file a write to it would use: a missing or read-only folder is
// an output error before the render, not after it.
Status checkOutputPath(const std::filesystem::path& path);

// The --stats JSON (<tessera/stats.h>'s statsJson), all-or-nothing like
// every output file.
Status writeStatsJson(const std::filesystem::path& path, const std::string& json);

// The beauty as a display image (<tessera/image_output.h>'s writePng); by
// default exposure 0, the neutral operator, 8 bits.
Status writeFramePng(const std::filesystem::path& path, const RgbaImage& beauty,
                     const DisplaySettings& display = {}, const PngWriteOptions& options = {});

// Automatic exposure (SHADING.md "Output"): the exposure E, in stops, whose
// 2^E maps the log-average luminance of the covered pixels (alpha > 0) to
// middle grey 0.18:
//   Y = 0.2126 R + 0.7152 G + 0.0722 B,  L = exp(mean ln(Y + 1e-4)),  E = log2(0.18 / L).
// Background pixels (alpha 0) do not count, nor do pixels with a non-finite Y;
// negative Y counts as 0. 0 when no pixel counts.
float autoExposure(const RgbaImage& image);

}  // namespace tessera
