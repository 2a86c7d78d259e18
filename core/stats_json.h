// The --stats file: what a render did and how long each stage took, as JSON.
#pragma once

#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/render.h"

namespace tessera {

struct StageTimings {  // milliseconds of the stages outside render()
  double load = 0, write = 0, total = 0;
};

std::string statsJson(const RenderStats& stats, const StageTimings& timings,
                      const std::string& scene_path);

// Written all-or-nothing, like every output file.
Status writeStatsJson(const std::filesystem::path& path, const std::string& json);

}  // namespace tessera
