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

#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/renderer.h>
#include <tessera/stats.h>

#include "app/cli_options.h"
#include "app/progress.h"

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The library's messages name no flag; the CLI adds the one that helps.
std::string flagHint(const tessera::Error& e) {
  if (e.kind == tessera::ErrorKind::Resource &&
      e.message.find("memory budget") != std::string::npos)
    return " (set it with --memory-budget MB)";
  if (e.message.find("outside the scene's folder") != std::string::npos)
    return " (allow it with --allow-path DIR)";
  return {};
}

int fail(const tessera::Error& e) {
  std::fprintf(stderr, "tessera: %s%s\n", e.message.c_str(), flagHint(e).c_str());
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

  for (const std::filesystem::path& out : outputPaths(options)) {
    if (Status s = checkOutputPath(out); !s) return fail(s.error());
  }

  auto t0 = Clock::now();
  LoadOptions load_options;
  load_options.scene_index = options.scene_index;
  load_options.allowed_paths = options.allow_paths;
  load_options.memory_budget = options.settings.memory_budget;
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
  Renderer renderer(options.settings.threads);
  Frame frame_storage;
  Frame* const frame = &frame_storage;
  if (Status s = renderer.render(loaded->scene, options.settings, *frame, {&progress, nullptr});
      !s)
    return fail(makeError(s.error().kind, options.scene.string() + ": " + s.error().message));
  if (!options.quiet) {
    for (const std::string& w : frame->warnings)
      std::fprintf(stderr, "warning: %s: %s\n", options.scene.string().c_str(), w.c_str());
  }

  // --exposure auto: from the first variant's image, the same for every PNG.
  DisplaySettings display = options.display;
  if (options.auto_exposure && !frame->images.empty()) {
    display.exposure = autoExposure(frame->images.front().image);
    if (!options.quiet) std::fprintf(stderr, "exposure auto: %+.3f stops\n", display.exposure);
  }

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
      if (Status s = writeFramePng(png, vi.image, display); !s) return fail(s.error());
    }
  }
  if (options.heatmap) {
    if (Status s = writeHeatmapPng(*options.heatmap, frame->gbuffer, frame->light_count); !s)
      return fail(s.error());
  }
  timings.write = msSince(t0);
  timings.total = msSince(t_total);
  if (options.stats) {
    const DisplayStats display_stats{display.exposure, options.auto_exposure,
                                     std::string(tonemapName(display.tonemap)), display.bits};
    const std::string json =
        statsJson(frame->stats, timings, options.scene.string(), &display_stats);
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
