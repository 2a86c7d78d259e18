// The --stats file: what a render did and how long each stage took, as JSON.
#pragma once

#include <filesystem>
#include <string>

#include <tessera/error.h>
#include <tessera/renderer.h>

namespace tessera {

struct StageTimings {  // milliseconds of the stages outside render()
  double load = 0;
  double write = 0;                      // every output file: write_exr + write_png + the rest
  double write_exr = 0, write_png = 0;   // parts of write
  double total = 0;
};

// How the display images were made (the CLI's --exposure, --tonemap,
// --png-bits): the "display" object of the stats.
struct DisplayStats {
  double exposure = 0;         // stops, as applied: the chosen value under auto exposure
  bool auto_exposure = false;  // exposure came from the frame (--exposure auto)
  std::string tonemap = "neutral";
  int png_bits = 8;
};

// `display` may be null: no "display" object then.
std::string statsJson(const RenderStats& stats, const StageTimings& timings,
                      const std::string& scene_path, const DisplayStats* display = nullptr);


}  // namespace tessera
