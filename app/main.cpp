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
#include <memory>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <thread>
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
  // Nothing is written from the G-buffer (no AOV, no heatmap): the beauty
  // may be written over its planes, 33 MB of page faults fewer at 1080p.
  settings.image_takes_gbuffer_planes = options.aovs.empty() && !options.heatmap;

  struct Failure {
    int frame;
    Error error;
  };
  std::vector<Failure> failures;
  size_t done = 0;
  bool first_render = true;

  // What a frame's messages and JSON lines say about it.
  struct FrameInfo {
    Job job;
    FrameOutputs outputs;
    std::string counter;  // "[i/n]"
    // Its stderr lines (warnings, the exposure chosen), printed when it is
    // reported: the frame before it may still be going in place.
    std::vector<std::string> notes;
  };
  auto printNotes = [](FrameInfo& f) {
    for (const std::string& line : f.notes) std::fprintf(stderr, "%s\n", line.c_str());
    f.notes.clear();
  };
  auto frameJson = [&](const FrameInfo& f, const char* status) {
    std::string s = "{\"frame\":" + (f.job.frame ? std::to_string(*f.job.frame) : "null");
    s += ",\"time\":" + (f.job.time ? cli::jsonNumber(*f.job.time) : "null");
    s += ",\"status\":\"" + std::string(status) + "\",\"outputs\":[";
    bool comma = false;
    for (const fs::path& p : f.outputs.all()) {
      if (comma) s += ',';
      s += jsonString(p);
      comma = true;
    }
    return s + "]";
  };
  // A failed frame: stop here (false), or note it and go on
  // (--continue-on-error: true).
  auto frameFailed = [&](FrameInfo& f, Error e) -> bool {
    printNotes(f);
    if (sequence) e.message += " (" + frameLabel(f.job) + ")";
    jsonl.write(frameJson(f, "failed") + ",\"error\":" + jsonString(e.message) +
                ",\"exit_code\":" + std::to_string(int(e.kind)) + "}");
    failures.push_back({f.job.frame.value_or(0), e});
    if (options.continue_on_error && sequence) {
      std::fprintf(stderr, "tessera: %s%s\n", e.message.c_str(), flagHint(e).c_str());
      return true;
    }
    return false;
  };

  // A frame whose files are written, being put in place. In a sequence that
  // is done on a thread of its own while the next frame renders: syncing
  // the files and renaming them waits on the disk (~25 ms of a 1080p EXR's
  // ~55 ms here), and the render need not wait for it.
  struct Publishing {
    FrameInfo info;
    std::unique_ptr<PendingFiles> pending;
    RenderStats stats;
    StageTimings timings;
    DisplayStats display;
    Clock::time_point t_frame;
    Status written;  // the outcome, once done
    std::string stats_json;
    std::exception_ptr exception;  // thrown while publishing: rethrown by settle()
    std::thread thread;
    ~Publishing() {  // an exception on the way out waits for the thread too
      if (thread.joinable()) thread.join();
    }
  };
  // Syncs and renames the frame's files, then writes its stats file.
  const auto publish = [&options](Publishing& p) {
    try {
      const auto t_publish = Clock::now();
      p.written = p.pending->publish();
      p.timings.write += msSince(t_publish);
      p.timings.total = msSince(p.t_frame) + p.timings.load;
      if (!p.written) return;
      p.stats_json = statsJson(p.stats, p.timings, options.scene.string(), &p.display);
      if (options.stats) {
        const size_t stats_index = p.info.outputs.others.size() - (options.heatmap ? 2 : 1);
        p.written = writeStatsJson(p.info.outputs.others[stats_index], p.stats_json);
      }
    } catch (...) {  // out of memory, or a bug: main() reports it, as on this thread
      p.exception = std::current_exception();
    }
  };
  std::unique_ptr<Publishing> publishing;  // after `publish`: destroyed (joined) first
  // Waits for the frame being put in place, if any, and reports it: false
  // when its failure ends the run (failures.back() says why).
  auto settle = [&]() -> bool {
    if (!publishing) return true;
    const std::unique_ptr<Publishing> p = std::move(publishing);
    if (p->thread.joinable()) p->thread.join();
    if (p->exception) std::rethrow_exception(p->exception);
    if (!p->written) return frameFailed(p->info, p->written.error());
    printNotes(p->info);
    ++done;
    if (!options.quiet && sequence)
      std::fprintf(stderr, "%s %s t=%gs: %.1f ms, wrote %s\n", frameLabel(p->info.job).c_str(),
                   p->info.counter.c_str(), p->info.job.time.value_or(0.0), p->timings.total,
                   p->info.outputs.exrs.front().c_str());
    jsonl.write(frameJson(p->info, "rendered") + ",\"stats\":" + cli::compactJson(p->stats_json) +
                "}");
    return true;
  };
  // Only a sequence has a next frame to overlap; a single frame syncs its
  // EXR on the EXR writer's thread while the PNG encodes (SyncInWriter).
  // No two frames share a file (--frames refuses a frame listed twice), so
  // a frame never writes what the one before is still putting in place.
  const bool overlap_publish = jobs.size() > 1;

  for (size_t index = 0; index < jobs.size(); ++index) {
    if (cli::stopSignal() != 0) break;
    const Job& job = jobs[index];
    const auto t_frame = Clock::now();
    FrameInfo info{job, frameOutputs(options, job),
                   "[" + std::to_string(index + 1) + "/" + std::to_string(jobs.size()) + "]"};
    const FrameOutputs& outputs = info.outputs;

    if (options.skip_existing) {
      std::string why;
      if (outputsComplete(options, outputs, why)) {
        if (!settle()) return fail(failures.back().error);
        ++done;
        if (!options.quiet && sequence)
          std::fprintf(stderr, "%s %s: skipped, %s exists\n", frameLabel(job).c_str(),
                       info.counter.c_str(), outputs.exrs.front().c_str());
        jsonl.write(frameJson(info, "skipped") + "}");
        continue;
      }
      if (!why.empty() && !options.quiet)
        info.notes.push_back(frameLabel(job) + " " + info.counter + ": rendering again: " + why);
    }

    // Every file of the frame can be written (a frame writes all or none
    // of its files, short of a full disk).
    Status writable;
    for (const fs::path& p : outputs.all()) {
      if (writable) writable = checkOutputPath(p);
    }
    if (!writable) {
      if (!settle()) return fail(failures.back().error);
      if (frameFailed(info, writable.error())) continue;
      return fail(failures.back().error);
    }

    if (job.time) settings.time = *job.time;
    StageTimings timings;
    timings.load = first_render ? load_ms : 0.0;
    first_render = false;
    const Status rendered =
        renderer.render(loaded->scene, settings, *frame, {&progress, &cli::stopFlag()});
    if (!rendered) {
      if (!settle()) return fail(failures.back().error);  // reported before this one
      if (rendered.error().kind == ErrorKind::Cancelled && cli::stopSignal() != 0) break;
      if (frameFailed(info, makeError(rendered.error().kind,
                                      options.scene.string() + ": " + rendered.error().message)))
        continue;
      return fail(failures.back().error);
    }
    if (!options.quiet) {
      for (const std::string& w : frame->warnings)
        info.notes.push_back("warning: " + options.scene.string() + ": " + w);
    }

    // --exposure auto: from the first variant's image, the same for every PNG.
    DisplaySettings display = options.display;
    if (options.auto_exposure && !frame->images.empty()) {
      display.exposure = autoExposure(frame->images.front().image);
      if (!options.quiet) {
        char line[64];
        std::snprintf(line, sizeof line, "exposure auto: %+.3f stops", display.exposure);
        info.notes.push_back(line);
      }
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
    auto pending = std::make_unique<PendingFiles>(overlap_publish
                                                      ? PendingFiles::When::SyncOnPublish
                                                      : PendingFiles::When::SyncInWriter);
    exr_options.exr.pending = pending.get();
    png_options.pending = pending.get();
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
    const Status written = !exr_written ? exr_written : png_written;
    timings.write = msSince(t0);
    // The previous frame went in place while this one rendered and was
    // written (on a disk that takes ~40 ms for an EXR, those overlap too):
    // reported before this one.
    if (!settle()) return fail(failures.back().error);
    if (!written) {  // `pending` removes the files written
      if (frameFailed(info, written.error())) continue;
      return fail(failures.back().error);
    }

    publishing = std::make_unique<Publishing>();
    Publishing& p = *publishing;
    p.info = info;  // a copy: `outputs` still refers to `info`
    p.pending = std::move(pending);
    p.stats = frame->stats;
    p.timings = timings;
    p.display = DisplayStats{display.exposure, options.auto_exposure,
                             std::string(tonemapName(display.tonemap)), display.bits};
    p.t_frame = t_frame;
    if (overlap_publish) {
      try {
        p.thread = std::thread([&publish, &p] { publish(p); });
      } catch (const std::system_error&) {
        publish(p);  // no thread to be had: here, now
      }
    } else {
      publish(p);
    }
  }
  // The last frame (or the one written before a stop) goes in place.
  if (!settle()) return fail(failures.back().error);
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
