// tessera: the command-line tool. Parses arguments, loads the scene,
// renders every variant asked for from one raster pass, writes the files.
// Messages are one line on stderr; the exit code says what failed (2 usage,
// 3 scene, 4 output, 5 resource limit; 1 only for an internal error).
#include <chrono>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <OpenEXR/ImfThreading.h>

#include "app/cli_options.h"
#include "core/atomic_file.h"
#include "core/frame_output.h"
#include "core/gltf_loader.h"
#include "core/render.h"
#include "core/resource_budget.h"
#include "core/stats_json.h"

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int fail(const tessera::Error& e) {
  std::fprintf(stderr, "tessera: %s\n", e.message.c_str());
  return static_cast<int>(e.kind);
}

// Every file the run will write, so a missing or unwritable folder is an
// output error before the render, not after it.
std::vector<std::filesystem::path> outputPaths(const tessera::cli::RenderOptions& options) {
  using tessera::cli::variantPath;
  std::vector<std::filesystem::path> paths;
  const bool several = options.settings.variants.size() > 1;
  for (tessera::ShadingVariant v : options.settings.variants) {
    const std::string_view name = tessera::variantName(v);
    paths.push_back(several ? variantPath(options.exr, name) : options.exr);
    if (options.png) paths.push_back(several ? variantPath(*options.png, name) : *options.png);
  }
  if (options.stats) paths.push_back(*options.stats);
  if (options.heatmap) paths.push_back(*options.heatmap);
  return paths;
}

int runRender(const tessera::cli::RenderOptions& options) {
  using namespace tessera;
  const auto t_total = Clock::now();
  StageTimings timings;

  // AtomicFile::create makes (and its destructor removes) the temporary file
  // the real write will use: the same checks, nothing left behind.
  for (const std::filesystem::path& out : outputPaths(options)) {
    Expected<AtomicFile> probe = AtomicFile::create(out);
    if (!probe) return fail(probe.error());
  }

  auto t0 = Clock::now();
  LoadOptions load_options;
  load_options.scene_index = options.scene_index;
  load_options.allowed_paths = options.allow_paths;
  load_options.memory_budget = options.memory_budget;
  Expected<LoadedScene> loaded = loadGltf(options.scene, load_options);
  if (!loaded) return fail(loaded.error());
  timings.load = msSince(t0);
  if (!options.quiet) {
    for (const std::string& w : loaded->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  }

  if (options.camera) {
    Expected<Camera> camera = selectCamera(loaded->scene, *options.camera);
    if (!camera)
      return fail(makeError(camera.error().kind,
                            options.scene.string() + ": " + camera.error().message));
    loaded->scene.camera = *camera;
  }

  Progress progress(!options.quiet);
  RenderSettings settings = options.settings;
  settings.progress = &progress;
  if (Status s = checkFrameBudget(loaded->scene, settings, options.memory_budget,
                                  options.scene.string());
      !s)
    return fail(s.error());
  Expected<Frame> frame = render(loaded->scene, settings);
  if (!frame) return fail(frame.error());
  if (!options.quiet) {
    for (const std::string& w : frame->warnings)
      std::fprintf(stderr, "warning: %s: %s\n", options.scene.string().c_str(), w.c_str());
  }

  // OpenEXR compresses lines on its own threads; give it the same count.
  Imf::setGlobalThreadCount(frame->stats.threads);
  t0 = Clock::now();
  const bool several = frame->images.size() > 1;
  for (const VariantImage& vi : frame->images) {
    const std::string_view name = variantName(vi.variant);
    const auto exr = several ? cli::variantPath(options.exr, name) : options.exr;
    if (Status s = writeFrameExr(exr, vi.image, frame->gbuffer, options.aovs, &frame->light_count);
        !s)
      return fail(s.error());
    if (options.png) {
      const auto png = several ? cli::variantPath(*options.png, name) : *options.png;
      if (Status s = writeFramePng(png, vi.image, options.exposure); !s) return fail(s.error());
    }
  }
  if (options.heatmap) {
    if (Status s = writeHeatmapPng(*options.heatmap, frame->gbuffer, frame->light_count); !s)
      return fail(s.error());
  }
  timings.write = msSince(t0);
  timings.total = msSince(t_total);
  if (options.stats) {
    const std::string json = statsJson(frame->stats, timings, options.scene.string());
    if (Status s = writeStatsJson(*options.stats, json); !s) return fail(s.error());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tessera::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  tessera::Expected<Parsed> parsed = parseCommandLine(args);
  if (!parsed) return fail(parsed.error());
  switch (parsed->command) {
    case Command::Help:
      std::fputs(mainHelp().c_str(), stdout);
      return 0;
    case Command::RenderHelp:
      std::fputs(renderHelp().c_str(), stdout);
      return 0;
    case Command::Version:
      std::puts("tessera 0.1.0");
      return 0;
    case Command::Render:
      // Errors are values; an exception here is out of memory or a bug.
      try {
        return runRender(parsed->render);
      } catch (const std::bad_alloc&) {
        return fail(tessera::makeError(tessera::ErrorKind::Resource,
                                       parsed->render.scene.string() + ": out of memory"));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "tessera: %s: internal error: %s\n",
                     parsed->render.scene.string().c_str(), e.what());
        return 1;
      }
  }
  return 0;
}
