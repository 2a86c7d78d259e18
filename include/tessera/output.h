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

// light_count is needed (non-empty) when aovs holds Aov::LightCount.
// With `data_window` (a region of the frame, Frame::region) only its pixels
// are stored: the EXR's data window is the region, its display window the
// whole frame.
Status writeFrameExr(const std::filesystem::path& path, const RgbaImage& beauty,
                     const GBuffer& gbuffer, const std::vector<Aov>& aovs,
                     const Plane<float>* light_count = nullptr,
                     const std::optional<PixelRect>& data_window = std::nullopt);

// The channel names writeFrameExr writes for `aovs`, in its order: R, G, B,
// A, then each AOV's.
std::vector<std::string> frameExrChannels(const std::vector<Aov>& aovs);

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
                     const DisplaySettings& display = {});

// Automatic exposure (SHADING.md "Output"): the exposure E, in stops, whose
// 2^E maps the log-average luminance of the covered pixels (alpha > 0) to
// middle grey 0.18:
//   Y = 0.2126 R + 0.7152 G + 0.0722 B,  L = exp(mean ln(Y + 1e-4)),  E = log2(0.18 / L).
// Background pixels (alpha 0) do not count, nor do pixels with a non-finite Y;
// negative Y counts as 0. 0 when no pixel counts.
float autoExposure(const RgbaImage& image);

}  // namespace tessera
