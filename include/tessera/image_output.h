// Writing frames to disk: OpenEXR (linear float, beauty plus AOV channels)
// and PNG (display image: exposed, tone mapped, sRGB, 8 or 16 bits).
//
// Every writer writes to a temporary file in the target folder and renames
// it into place only when the whole file was written, so a failed write
// leaves no partial file and never destroys an existing one.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <tessera/error.h>

namespace tessera {

// One named float channel of width*height values, row 0 at the top.
struct ImageChannel {
  std::string name;  // EXR channel name, e.g. "R", "Z", "N.X", "albedo.R"
  const float* data = nullptr;
};

// Writes a ZIP-compressed float EXR. Channels are written in the given
// order (the EXR format itself sorts them by name in the header).
Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels);

// Tone-mapping operators for display images (SHADING.md "Output"):
//   None      clamp to [0, 1]
//   Neutral   Khronos PBR Neutral: the identity up to 0.76 (its start of
//             compression), then a smooth roll-off toward white that
//             desaturates; the default
//   Reinhard  c / (1 + c) per channel
//   Aces      the fitted ACES filmic curve (Narkowicz 2015) per channel
enum class Tonemap { None, Neutral, Reinhard, Aces };

// none, neutral, reinhard, aces
std::optional<Tonemap> parseTonemap(std::string_view name);
std::string_view tonemapName(Tonemap op);

// How a linear image becomes a display image, per pixel:
//   stored = quantize(srgb(tonemap(linear * 2^exposure)))
// with negatives and NaN taken as 0. EXRs never see these settings.
struct DisplaySettings {
  float exposure = 0.0f;               // stops (finite); see autoExposure in <tessera/output.h>
  Tonemap tonemap = Tonemap::Neutral;  // operator
  int bits = 8;                        // 8 or 16 bits per channel
};

// Writes an sRGB PNG (RGB, 8 or 16 bits, sRGB chunk) of linear RGB planes
// through `display`'s transform. A bad size, a missing plane, a non-finite
// exposure or a bit depth other than 8 or 16 is a usage error.
Status writePng(const std::filesystem::path& path, int width, int height, const float* r,
                const float* g, const float* b, const DisplaySettings& display = {});

// sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
float linearToSrgb(float linear);
// Its inverse, for display colours that must come out of writePng unchanged.
float srgbToLinear(float encoded);

}  // namespace tessera
