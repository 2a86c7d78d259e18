// tessera: the command-line tool. Parses arguments, loads the scene once,
// renders every frame asked for through one Renderer (every variant of a
// frame from one raster pass), writes the files; `tessera assemble` joins
// region EXRs. Messages are one line on stderr; the exit code says what
// failed (2 usage, 3 scene, 4 output, 5 resource limit, 128 + signal when
// stopped by SIGINT/SIGTERM; 1 only for an internal error).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <map>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <tbb/task_arena.h>

#include <tessera/animation.h>
#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/renderer.h>
#include <tessera/stats.h>

#include "app/assemble.h"
#include "app/cli_options.h"
#include "app/frames.h"
#include "app/json_line.h"
#include "app/progress.h"
#include "app/run_beside.h"
#include "app/signals.h"

namespace {

namespace fs = std::filesystem;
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

// One frame to render: its number (with --frames) and its time.
struct Job {
  std::optional<int> frame;
  std::optional<double> time;
};

// The files one frame writes: the EXRs (one per variant), then the rest.
struct FrameOutputs {
  std::vector<fs::path> exrs, others;
  std::vector<fs::path> all() const {
    std::vector<fs::path> v = exrs;
    v.insert(v.end(), others.begin(), others.end());
    return v;
  }
};

FrameOutputs frameOutputs(const tessera::cli::RenderOptions& options, const Job& job) {
  using tessera::cli::variantPath;
  auto named = [&](const fs::path& p) {
    return job.frame ? tessera::cli::framePath(p, *job.frame) : p;
  };
  FrameOutputs out;
  const bool several = options.settings.variants.size() > 1;
  // --exr-layout parts|layers: every variant in the one -o file.
  const bool one_exr = options.exr_layout != tessera::ExrLayout::Files;
  if (one_exr) out.exrs.push_back(named(options.exr));
  for (tessera::ShadingVariant v : options.settings.variants) {
    const std::string_view name = tessera::variantName(v);
    if (!one_exr)
      out.exrs.push_back(several ? variantPath(named(options.exr), name) : named(options.exr));
    if (options.png)
      out.others.push_back(several ? variantPath(named(*options.png), name) : named(*options.png));
  }
  if (options.stats) out.others.push_back(named(*options.stats));
  if (options.heatmap) out.others.push_back(named(*options.heatmap));
  return out;
}

// --skip-existing: every output is there and every EXR reads back whole,
// with the parts, channels and channel types (and, where the options fix
// them, the windows) this run would write. `why` says what is missing when
// an output exists but is not.
bool outputsComplete(const tessera::cli::RenderOptions& options, const FrameOutputs& out,
                     std::string& why) {
  using namespace tessera;
  std::error_code ec;
  const std::vector<FrameExrPart> wanted =
      frameExrParts(options.settings.variants, options.aovs, options.exr_layout,
                    options.exr_options.half);
  for (const fs::path& p : out.exrs) {
    if (!fs::exists(p, ec)) return false;
    Expected<std::vector<ExrPart>> parts = readExrParts(p);
    if (!parts) {
      why = parts.error().message;
      return false;
    }
    if (parts->size() != wanted.size()) {
      why = p.string() + ": other parts than this render writes";
      return false;
    }
    for (size_t i = 0; i < wanted.size(); ++i) {
      const ExrPart& part = (*parts)[i];
      const ExrImage& image = part.image;
      std::map<std::string, ExrPixelType> have, want;
      for (const ExrChannelPixels& c : image.channels) have[c.name] = c.type;
      for (size_t k = 0; k < wanted[i].channels.size(); ++k)
        want[wanted[i].channels[k]] = wanted[i].types[k];
      if (part.name != wanted[i].name || have != want) {
        why = p.string() + ": other channels than this render writes";
        return false;
      }
      const RenderSettings& s = options.settings;
      if (s.width && s.height &&
          !(image.display_window == PixelRect{0, 0, *s.width, *s.height})) {
        why = p.string() + ": another image size";
        return false;
      }
      const PixelRect data = s.region ? *s.region : image.display_window;
      if (!(image.data_window == data)) {
        why = p.string() + ": another data window";
        return false;
      }
    }
  }
  for (const fs::path& p : out.others) {
    if (!fs::is_regular_file(p, ec) || fs::file_size(p, ec) == 0) return false;
  }
  return true;
}

std::string frameLabel(const Job& job) {
  return job.frame ? "frame " + std::to_string(*job.frame) : std::string("frame");
}

class JsonLines {
 public:
  explicit JsonLines(std::FILE* f, bool owned) : file_(f), owned_(owned) {}
  ~JsonLines() {
    if (owned_ && file_) std::fclose(file_);
  }
  JsonLines(const JsonLines&) = delete;
  JsonLines& operator=(const JsonLines&) = delete;
  void write(const std::string& line) {
    if (!file_) return;
    std::fputs(line.c_str(), file_);
    std::fputc('\n', file_);
    std::fflush(file_);
  }

 private:
  std::FILE* file_;
  bool owned_;
};

int runRender(const tessera::cli::RenderOptions& options) {
  using namespace tessera;
  using tessera::cli::jsonString;
  const auto t_start = Clock::now();

  std::vector<Job> jobs;
  if (options.frames) {
    for (int f : *options.frames) jobs.push_back({f, double(f) / options.fps});
  } else {
    jobs.push_back({std::nullopt, options.time});
  }
  const bool sequence = options.frames.has_value();

  // Before the scene loads: every file of a single frame, and every folder a
  // sequence writes to (probed once, through a path not in the way: a folder
  // where one frame's file should be fails that frame alone, below). A
  // missing or unwritable folder is an output error now, not after a frame.
  {
    std::map<fs::path, fs::path> folders;
    for (const Job& job : jobs) {
      for (const fs::path& p : frameOutputs(options, job).all()) {
        std::error_code ec;
        const fs::file_status st = fs::status(p, ec);
        if (jobs.size() > 1 && fs::exists(st) && !fs::is_regular_file(st) &&
            folders.count(p.parent_path()) == 0)
          continue;
        if (jobs.size() == 1) {
          if (Status s = checkOutputPath(p); !s) return fail(s.error());
        }
        folders.emplace(p.parent_path(), p);
      }
    }
    for (const auto& [folder, path] : folders) {
      if (Status s = checkOutputPath(path); !s) return fail(s.error());
    }
  }
  std::FILE* jsonl_file = nullptr;
  if (options.stats_jsonl) {
    if (*options.stats_jsonl == "-") {
      jsonl_file = stdout;
    } else {
      jsonl_file = std::fopen(options.stats_jsonl->c_str(), "a");
      if (!jsonl_file)
        return fail(makeError(ErrorKind::Output,
                              options.stats_jsonl->string() + ": cannot open for appending"));
    }
  }
  JsonLines jsonl(jsonl_file, jsonl_file && jsonl_file != stdout);

  auto t0 = Clock::now();
  LoadOptions load_options;
  load_options.scene_index = options.scene_index;
  load_options.allowed_paths = options.allow_paths;
  load_options.memory_budget = options.settings.memory_budget;
  // The loader decodes textures in parallel: on --threads' threads, as the frames.
  std::optional<Expected<LoadedScene>> load_result;
  tbb::task_arena load_arena(options.settings.threads > 0 ? options.settings.threads
                                                          : tbb::task_arena::automatic);
  load_arena.execute([&] { load_result.emplace(loadGltf(options.scene, load_options)); });
  Expected<LoadedScene>& loaded = *load_result;
  if (!loaded) return fail(loaded.error());
  const double load_ms = msSince(t0);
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

  // --animation NAME|INDEX: one the file has (the message lists them).
  if (Expected<std::vector<uint32_t>> selected =
          selectAnimations(loaded->scene, options.settings.animation);
      !selected)
    return fail(makeError(selected.error().kind,
                          options.scene.string() + ": " + selected.error().message));

  // Stage progress for one frame, or on a terminal; a log gets one line per
  // frame of a sequence instead.
  Progress progress(!options.quiet && (!sequence || isatty(STDERR_FILENO)));
  Renderer renderer(options.settings.threads);
  Frame frame_storage;
  Frame* const frame = &frame_storage;
  RenderSettings settings = options.settings;

  struct Failure {
    int frame;
    Error error;
  };
  std::vector<Failure> failures;
  size_t done = 0;
  bool first_render = true;

  for (size_t index = 0; index < jobs.size(); ++index) {
    if (cli::stopSignal() != 0) break;
    const Job& job = jobs[index];
    const auto t_frame = Clock::now();
    const FrameOutputs outputs = frameOutputs(options, job);
    const std::string counter = "[" + std::to_string(index + 1) + "/" +
                                std::to_string(jobs.size()) + "]";
    auto outputsJson = [&] {
      std::string s = "[";
      for (const fs::path& p : outputs.all()) {
        if (s.size() > 1) s += ',';
        s += jsonString(p);
      }
      return s + "]";
    };
    auto frameJson = [&](const char* status) {
      std::string s = "{\"frame\":" + (job.frame ? std::to_string(*job.frame) : "null");
      s += ",\"time\":" + (job.time ? cli::jsonNumber(*job.time) : "null");
      s += ",\"status\":\"" + std::string(status) + "\",\"outputs\":" + outputsJson();
      return s;
    };

    if (options.skip_existing) {
      std::string why;
      if (outputsComplete(options, outputs, why)) {
        ++done;
        if (!options.quiet && sequence)
          std::fprintf(stderr, "%s %s: skipped, %s exists\n", frameLabel(job).c_str(),
                       counter.c_str(), outputs.exrs.front().c_str());
        jsonl.write(frameJson("skipped") + "}");
        continue;
      }
      if (!why.empty() && !options.quiet)
        std::fprintf(stderr, "%s %s: rendering again: %s\n", frameLabel(job).c_str(),
                     counter.c_str(), why.c_str());
    }

    // A failed frame: stop here, or note it and go on (--continue-on-error).
    auto frameFailed = [&](Error e) -> bool {
      if (sequence) e.message += " (" + frameLabel(job) + ")";
      jsonl.write(frameJson("failed") + ",\"error\":" + jsonString(e.message) +
                  ",\"exit_code\":" + std::to_string(int(e.kind)) + "}");
      failures.push_back({job.frame.value_or(0), e});
      if (options.continue_on_error && sequence) {
        std::fprintf(stderr, "tessera: %s%s\n", e.message.c_str(), flagHint(e).c_str());
        return true;
      }
      return false;
    };

    // Every file of the frame can be written (a frame writes all or none
    // of its files, short of a full disk).
    Status writable;
    for (const fs::path& p : outputs.all()) {
      if (writable) writable = checkOutputPath(p);
    }
    if (!writable) {
      if (frameFailed(writable.error())) continue;
      return fail(failures.back().error);
    }

    if (job.time) settings.time = *job.time;
    StageTimings timings;
    timings.load = first_render ? load_ms : 0.0;
    first_render = false;
    if (Status s = renderer.render(loaded->scene, settings, *frame,
                                   {&progress, &cli::stopFlag()});
        !s) {
      if (s.error().kind == ErrorKind::Cancelled && cli::stopSignal() != 0) break;
      if (frameFailed(makeError(s.error().kind,
                                options.scene.string() + ": " + s.error().message)))
        continue;
      return fail(failures.back().error);
    }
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

    // The EXRs compress and the PNGs deflate on the frame's threads; the
    // headers say which camera, scene and settings made them.
    FrameExrOptions exr_options = options.exr_options;
    exr_options.exr.threads = frame->stats.threads;
    exr_options.exr.attributes = frameExrAttributes(*frame, settings, options.scene.string());
    // The PNGs leave one thread to the EXR writer beside them (below): on
    // two cores, three busy threads slowed the EXR's copies, and the EXR,
    // whose sync and rename wait on the disk, is the longer path (write
    // 99 -> 85 ms for the README command, bench/results/output.md).
    PngWriteOptions png_options;
    png_options.threads = std::max(1, frame->stats.threads - 1);
    const std::optional<PixelRect> data_window =
        settings.region ? std::optional<PixelRect>(frame->region) : std::nullopt;

    // The frame's files go in place together, once all are written
    // (PendingFiles). The EXRs are written on a thread of their own while
    // this one encodes the PNGs: the EXR writer mostly waits on the kernel
    // and the disk (copying 33 MB and syncing it), the PNG encoder computes.
    PendingFiles pending;
    exr_options.exr.pending = &pending;
    png_options.pending = &pending;
    t0 = Clock::now();
    Status exr_written;
    auto writeExrs = [&] {
      const auto t_exr = Clock::now();
      if (options.exr_layout != ExrLayout::Files) {
        exr_written = writeFrameExrs(outputs.exrs.front(), *frame, options.aovs,
                                     options.exr_layout, exr_options);
      } else {
        for (size_t i = 0; i < frame->images.size() && exr_written; ++i)
          exr_written = writeFrameExr(outputs.exrs[i], frame->images[i].image, frame->gbuffer,
                                      options.aovs, &frame->light_count, data_window,
                                      exr_options);
      }
      timings.write_exr = msSince(t_exr);
    };
    const Status png_written = cli::runBeside(writeExrs, [&] {
      const auto t_png = Clock::now();
      Status pngs;
      for (size_t i = 0; i < frame->images.size() && pngs && options.png; ++i)
        pngs = writeFramePng(outputs.others[i], frame->images[i].image, display, png_options);
      if (pngs && options.heatmap)
        pngs = writeHeatmapPng(outputs.others.back(), frame->gbuffer, frame->light_count);
      timings.write_png = msSince(t_png);
      return pngs;
    });
    Status written = !exr_written ? exr_written : png_written;
    if (written) written = pending.publish();
    timings.write = msSince(t0);
    timings.total = msSince(t_frame) + timings.load;
    std::string stats_json;
    if (written) {
      const DisplayStats display_stats{display.exposure, options.auto_exposure,
                                       std::string(tonemapName(display.tonemap)), display.bits};
      stats_json = statsJson(frame->stats, timings, options.scene.string(), &display_stats);
      if (options.stats) {
        const size_t stats_index = outputs.others.size() - (options.heatmap ? 2 : 1);
        written = writeStatsJson(outputs.others[stats_index], stats_json);
      }
    }
    if (!written) {
      if (frameFailed(written.error())) continue;
      return fail(failures.back().error);
    }
    ++done;
    if (!options.quiet && sequence)
      std::fprintf(stderr, "%s %s t=%gs: %.1f ms, wrote %s\n", frameLabel(job).c_str(),
                   counter.c_str(), job.time.value_or(0.0), timings.total,
                   outputs.exrs.front().c_str());
    jsonl.write(frameJson("rendered") + ",\"stats\":" + cli::compactJson(stats_json) + "}");
  }

  if (const int sig = cli::stopSignal(); sig != 0) {
    std::fprintf(stderr, "tessera: stopped by %s after %zu of %zu frames; temporary files "
                 "removed\n", sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal",
                 done, jobs.size());
    return cli::stopExitCode();
  }
  if (!failures.empty()) {
    std::string list;
    for (const Failure& f : failures) {
      if (!list.empty()) list += ", ";
      list += std::to_string(f.frame);
    }
    std::fprintf(stderr, "tessera: %zu of %zu frames failed: %s\n", failures.size(), jobs.size(),
                 list.c_str());
    return static_cast<int>(failures.front().error.kind);
  }
  if (!options.quiet && sequence)
    std::fprintf(stderr, "%zu frames in %.2f s\n", jobs.size(), msSince(t_start) / 1000.0);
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
    case Command::AssembleHelp:
      std::fputs(assembleHelp().c_str(), stdout);
      return 0;
    case Command::Version:
      std::puts("tessera 0.1.0");
      return 0;
    case Command::Assemble:
      installStopSignals(/*immediate=*/true);
      try {
        if (tessera::Status s = assembleExrs(parsed->assemble); !s) return fail(s.error());
        return 0;
      } catch (const std::bad_alloc&) {
        return fail(tessera::makeError(tessera::ErrorKind::Resource,
                                       parsed->assemble.output.string() + ": out of memory"));
      }
    case Command::Render:
      installStopSignals();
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
