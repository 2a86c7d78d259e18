// The tessera command line, parsed into options (no I/O here, so it can be
// tested alone).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <tessera/animation.h>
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
  // The EXRs: --exr-compression, --half (exr.half), --exr-layout. The
  // threads and header attributes are the frame's, set when writing.
  FrameExrOptions exr_options;
  ExrLayout exr_layout = ExrLayout::Files;
  int scene_index = -1;
  // --camera INDEX|NAME: one of the file's cameras (core/gltf_loader.h's
  // selectCamera); "default" sets settings.default_camera instead.
  std::optional<std::string> camera;
  bool quiet = false;
  // Folders besides the scene's own that its buffers and images may come from.
  std::vector<std::filesystem::path> allow_paths;

  // Frame sequences (app/frames.h). --frames SPEC: the frames, in order; the
  // output paths then hold a frame pattern (required for more than one).
  // Without it one frame is rendered at `time` (--time SEC), or at the
  // settings' default time.
  std::optional<std::vector<int>> frames;
  double fps = 24.0;            // --fps: a frame's time is frame / fps seconds
  std::optional<double> time;   // --time SEC
  bool skip_existing = false;   // --skip-existing: keep frames whose outputs are complete
  bool continue_on_error = false;  // --continue-on-error
  // --region X0,Y0,X1,Y1 is settings.region.
  // --stats-jsonl FILE|-: one JSON object per frame, one line each ("-": stdout).
  std::optional<std::filesystem::path> stats_jsonl;
};

// tessera assemble -o FULL.exr PART.exr...
struct AssembleOptions {
  std::filesystem::path output;
  std::vector<std::filesystem::path> parts;
};

enum class Command { Help, RenderHelp, Version, Render, Assemble, AssembleHelp };

struct Parsed {
  Command command = Command::Help;
  RenderOptions render;
  AssembleOptions assemble;
};

// ErrorKind::Usage with a one-line message on bad arguments.
Expected<Parsed> parseCommandLine(const std::vector<std::string>& args);

std::string mainHelp();
std::string renderHelp();
std::string assembleHelp();

// OUT.exr -> OUT.<variant>.exr when several variants are written.
std::filesystem::path variantPath(const std::filesystem::path& path, std::string_view variant);

}  // namespace tessera::cli
