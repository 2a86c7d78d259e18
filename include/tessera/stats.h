// The --stats file: what a render did and how long each stage took, as JSON.
#pragma once

#include <filesystem>
#include <string>

#include <tessera/error.h>
#include <tessera/renderer.h>

namespace tessera {

struct StageTimings {  // milliseconds of the stages outside render()
  double load = 0, write = 0, total = 0;
};

std::string statsJson(const RenderStats& stats, const StageTimings& timings,
                      const std::string& scene_path);


}  // namespace tessera
