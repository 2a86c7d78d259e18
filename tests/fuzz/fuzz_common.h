// Shared by the libFuzzer targets: a scratch folder for external URIs, and
// the small render every successfully loaded scene goes through.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <tessera/gltf.h>
#include <tessera/renderer.h>

namespace tessera::fuzz {

// A folder holding "a.bin" (64 bytes of floats) and "a.png" (a PNG header),
// so inputs that name them load; anything else a URI names is refused.
inline const std::filesystem::path& scratchFolder() {
  static const std::filesystem::path folder = [] {
    std::filesystem::path p =
        std::filesystem::temp_directory_path() / ("tessera-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    std::ofstream bin(p / "a.bin", std::ios::binary);
    for (int i = 0; i < 16; ++i) {
      const float v = static_cast<float>(i % 3) - 0.5f;
      bin.write(reinterpret_cast<const char*>(&v), sizeof v);
    }
    std::ofstream png(p / "a.png", std::ios::binary);
    png << "\x89PNG\r\n\x1a\n" << std::string("\0\0\0\x0dIHDR\0\0\0\x10\0\0\0\x10", 16);
    return p;
  }();
  return folder;
}

// Limits small enough that libFuzzer's 2 GiB RSS limit is never the one hit.
inline LoadOptions fuzzLoadOptions() {
  LoadOptions o;
  o.memory_budget = uint64_t{256} << 20;
  o.max_file_bytes = uint64_t{1} << 20;
  o.max_image_pixels = uint64_t{1} << 20;
  return o;
}

// A loaded scene is rendered small, so what validation let through is
// exercised by the pipeline too.
inline void renderSmall(const Scene& scene) {
  RenderSettings settings;
  settings.width = 24;
  settings.height = 16;
  settings.threads = 1;
  settings.tile_size = 8;
  settings.variants = {ShadingVariant::Phong, ShadingVariant::Flat};
  settings.memory_budget = uint64_t{256} << 20;  // the renderer refuses more, before allocating
  Expected<Frame> frame = render(scene, settings);
  (void)frame;
}

}  // namespace tessera::fuzz
