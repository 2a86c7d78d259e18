#include "scene/image_decode.h"

#include <algorithm>
#include <climits>
#include <cstring>
#include <memory>

#include "core/huge_pages.h"

namespace tessera {
namespace {

// stb_image's buffers (the decoded pixels, a JPEG's component planes, a
// PNG's inflated rows) from the large-buffer allocator: a 2048^2 texture is
// 16 MiB, which malloc maps in 4 KiB pages, 4,096 page faults each (tens of
// microseconds apiece on a VM); in huge pages, eight.
// (Null on failure: stb_image reports "out of memory".) Its decoded pixels
// are adopted by DecodedImage::rgba without a copy.
void* stbiReallocate(void* data, size_t old_bytes, size_t new_bytes) noexcept {
  void* grown = large::allocateOrNull(new_bytes);
  if (grown != nullptr && data != nullptr) {
    std::memcpy(grown, data, std::min(old_bytes, new_bytes));
    large::release(data);
  }
  return grown;  // null: `data` is still the caller's
}

}  // namespace
}  // namespace tessera

#define STBI_MALLOC(bytes) ::tessera::large::allocateOrNull(bytes)
#define STBI_FREE(data) ::tessera::large::release(data)
#define STBI_REALLOC_SIZED(data, old_bytes, new_bytes) \
  ::tessera::stbiReallocate(data, old_bytes, new_bytes)
// stb_image's functions are kept private to this file (STB_IMAGE_STATIC), so
// they cannot clash with a copy inside another library (tinygltf's).
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_NO_STDIO
#define STBI_FAILURE_USERMSG
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace tessera {

Expected<DecodedImage> decodeImage(const uint8_t* bytes, size_t size, uint64_t max_pixels,
                                   const std::string& what) {
  if (bytes == nullptr || size == 0) return makeError(ErrorKind::Scene, what + " is empty");
  if (size > size_t(INT_MAX))
    return makeError(ErrorKind::Resource, what + " is larger than 2 GiB encoded");
  const int n = int(size);
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(bytes, n, &w, &h, &channels))
    return makeError(ErrorKind::Scene,
                     what + " is not an image that can be decoded (" + stbi_failure_reason() + ")");
  if (w <= 0 || h <= 0)
    return makeError(ErrorKind::Scene, what + " has no pixels");
  if (uint64_t(w) * uint64_t(h) > max_pixels)
    return makeError(ErrorKind::Resource, what + " is " + std::to_string(w) + "x" +
                                              std::to_string(h) + " pixels, over the limit of " +
                                              std::to_string(max_pixels));
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(bytes, n, &w, &h, &channels, 4), stbi_image_free);
  if (!pixels)
    return makeError(ErrorKind::Scene,
                     what + " could not be decoded (" + stbi_failure_reason() + ")");
  DecodedImage out;
  out.width = w;
  out.height = h;
  out.channels = channels;
  out.rgba.adopt(pixels.release(), size_t(w) * size_t(h) * 4);
  return out;
}

}  // namespace tessera
