// Writing frames to disk: OpenEXR (linear float, beauty plus AOV channels)
// and PNG (sRGB 8-bit display image).
//
// Every writer writes to a temporary file in the target folder and renames
// it into place only when the whole file was written, so a failed write
// leaves no partial file and never destroys an existing one.
#pragma once

#include <filesystem>
#include <string>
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

// Writes an 8-bit sRGB PNG of linear RGB planes scaled by 2^exposure
// (SHADING.md "Output"); values are clamped to [0, 1] after scaling.
Status writePng(const std::filesystem::path& path, int width, int height, const float* r,
                const float* g, const float* b, float exposure = 0.0f);

// sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
float linearToSrgb(float linear);
// Its inverse, for display colours that must come out of writePng unchanged.
float srgbToLinear(float encoded);

}  // namespace tessera
