// The one place encoded images (PNG, JPEG, and what else stb_image reads:
// BMP, TGA, GIF's first frame, PSD, HDR, PNM) become pixels. The header's
// size is checked against a pixel limit before the decoder allocates, so a
// small file cannot claim a huge image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <tessera/error.h>

#include "core/large_array.h"

namespace tessera {

struct DecodedImage {
  int width = 0, height = 0;
  int channels = 0;           // in the file: 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA
  LargeArray<uint8_t> rgba;  // always 4 channels, 8 bits, row 0 at the top
};

// `what` names the image in messages ("scene.gltf: images[2]").
// ErrorKind::Resource when over max_pixels, ErrorKind::Scene when the bytes
// are not an image stb_image can read.
Expected<DecodedImage> decodeImage(const uint8_t* bytes, size_t size, uint64_t max_pixels,
                                   const std::string& what);

}  // namespace tessera
