// The tessera command line, parsed into options (no I/O here, so it can be
// tested alone).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <tessera/error.h>
#include <tessera/output.h>
#include <tessera/renderer.h>

namespace tessera::cli {

struct RenderOptions {
  std::filesystem::path scene;
  std::filesystem::path exr;
  std::optional<std::filesystem::path> png;
  std::optional<std::filesystem::path> stats;
  std::optional<std::filesystem::path> heatmap;  // light-count heat map PNG
  RenderSettings settings;
  std::vector<Aov> aovs;
  // The PNGs' display transform: --exposure E, --tonemap, --png-bits.
  DisplaySettings display;
  // --exposure auto: display.exposure comes from the frame (autoExposure).
  bool auto_exposure = false;
  int scene_index = -1;
  // --camera INDEX|NAME: one of the file's cameras (core/gltf_loader.h's
  // selectCamera); "default" sets settings.default_camera instead.
  std::optional<std::string> camera;
  bool quiet = false;
  // Folders besides the scene's own that its buffers and images may come from.
  std::vector<std::filesystem::path> allow_paths;
};

enum class Command { Help, RenderHelp, Version, Render };

struct Parsed {
  Command command = Command::Help;
  RenderOptions render;
};

// ErrorKind::Usage with a one-line message on bad arguments.
Expected<Parsed> parseCommandLine(const std::vector<std::string>& args);

std::string mainHelp();
std::string renderHelp();

// OUT.exr -> OUT.<variant>.exr when several variants are written.
std::filesystem::path variantPath(const std::filesystem::path& path, std::string_view variant);

}  // namespace tessera::cli
