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
#include <tessera/image.h>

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

// The same for a part of a frame: each channel still holds the whole
// width x height frame, only the pixels of `data_window` are stored, and the
// file's display window is the whole frame (its data window the part). An
// empty window, or one reaching outside the frame, is a usage error.
Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels, const PixelRect& data_window);

// Reading EXRs back (tessera assemble, --skip-existing): every channel's
// pixels exactly as stored.
enum class ExrPixelType { Uint, Half, Float };

struct ExrChannelPixels {
  std::string name;
  ExrPixelType type = ExrPixelType::Float;
  // The data window's pixels, row by row: 4 bytes each (2 for Half), in
  // host byte order.
  std::vector<unsigned char> bytes;
};

struct ExrImage {
  PixelRect display_window;  // half-open, in the file's pixel coordinates
  PixelRect data_window;     // the pixels stored
  std::vector<ExrChannelPixels> channels;  // sorted by name, as EXR lists them
};

// Reads every pixel of a scanline or tiled single-part EXR. A missing,
// unreadable, damaged or truncated file, a multi-part or deep file, or one
// with subsampled channels is an ErrorKind::Scene error (an input file)
// "<file>: <problem>".
Expected<ExrImage> readExr(const std::filesystem::path& path);

// Writes `image` with its windows and channel types, ZIP compressed and in
// increasing y like writeExr: float channels written from a frame's planes by
// writeExr, or read back and written again, give the same file byte for byte.
// Channel data that does not match the data window is a usage error.
Status writeExrImage(const std::filesystem::path& path, const ExrImage& image);

// Async-signal-safe: removes the temporary file of every output file this
// process is writing (the writers' all-or-nothing files), for a signal
// handler that must exit at once; a write then in progress fails.
void removeTemporaryOutputFiles() noexcept;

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
