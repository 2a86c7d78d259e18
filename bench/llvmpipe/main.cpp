// tessera_llvmpipe: the yardstick of issue 13. The frame `tessera render`
// makes, made by Mesa's llvmpipe through OpenGL 4.5 (EGL, surfaceless):
// the scene loaded by Tessera's loader, Tessera's camera matrices, a
// G-buffer pass into float targets holding what Tessera's G-buffer holds, a
// full-screen lighting pass with the same lights and maths, the beauty read
// back and written by Tessera's EXR and PNG writers. The process does the
// job of `tessera render SCENE -o OUT.exr --png OUT.png`, and prints how
// long each part took.
//
//   tessera_llvmpipe SCENE.gltf -o OUT.exr [--png OUT.png] [--width W] [--height H]
//                    [--frames N] [--threads N] [--aov z,normal,position,albedo]
//                    [--stats STATS.json] [--quiet]
//
// --frames N renders N more frames after the first (nothing changes between
// them) and reports the median, min and max of their G-buffer and lighting
// passes: llvmpipe's warm passes, its shaders compiled and its targets touched.
// --aov reads those G-buffer planes back into the EXR (as tessera render
// --aov does), to compare them with Tessera's; it is left out of the timings.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <GL/glcorearb.h>

#include <tessera/frame_camera.h>
#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/scene.h>

#include "deferred_passes.h"
#include "gbuffer_targets.h"
#include "gl_context.h"
#include "gl_program.h"
#include "gpu_lights.h"
#include "gpu_scene.h"

using namespace tessera;
using namespace tessera::llvmpipe;

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Options {
  std::string scene, exr, png, stats;
  std::optional<int> width, height;
  int frames = 0;   // warm frames after the first
  int threads = 2;  // LP_NUM_THREADS: the two cores Tessera is measured on
  std::vector<Aov> aovs;  // z, normal, position, albedo: G-buffer planes into the EXR
  bool quiet = false;
};

struct Spread {
  double median = 0, min = 0, max = 0;
};

Spread spread(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {median, v.front(), v.back()};
}

struct Timings {
  double load = 0, context = 0, compile = 0, upload = 0, targets = 0;
  double first_gbuffer = 0, first_lighting = 0;
  Spread warm_gbuffer, warm_lighting;
  double readback = 0, write_exr = 0, write_png = 0, total = 0;
};

const char* kUsage =
    "usage: tessera_llvmpipe SCENE.gltf|SCENE.glb -o OUT.exr [--png OUT.png] [--width W]\n"
    "                        [--height H] [--frames N] [--threads N] [--aov z,normal,position,albedo]\n"
    "                        [--stats STATS.json] [--quiet]\n";

int usage(const std::string& problem) {
  std::fprintf(stderr, "tessera_llvmpipe: %s\n%s", problem.c_str(), kUsage);
  return 2;
}

int fail(const Error& e) {
  std::fprintf(stderr, "tessera_llvmpipe: %s\n", e.message.c_str());
  return int(e.kind) == 6 ? 1 : int(e.kind);
}

std::optional<int> positiveInt(std::string_view text, int lo) {
  int v = 0;
  if (text.empty() || text.size() > 9) return std::nullopt;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  if (v < lo) return std::nullopt;
  return v;
}

// Returns the exit code of a usage error, or 0.
int parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "-o") {
      if (!value(o.exr)) return usage("-o needs a file");
    } else if (a == "--png") {
      if (!value(o.png)) return usage("--png needs a file");
    } else if (a == "--stats") {
      if (!value(o.stats)) return usage("--stats needs a file");
    } else if (a == "--width" || a == "--height" || a == "--frames" || a == "--threads") {
      if (!value(v)) return usage(std::string(a) + " needs a number");
      const std::optional<int> n = positiveInt(v, a == "--frames" ? 0 : 1);
      if (!n) return usage(std::string(a) + ": '" + v + "' is not a valid number");
      if (a == "--width") o.width = *n;
      if (a == "--height") o.height = *n;
      if (a == "--frames") o.frames = *n;
      if (a == "--threads") o.threads = *n;
    } else if (a == "--aov") {
      if (!value(v)) return usage("--aov needs a list");
      o.aovs.clear();
      for (size_t at = 0; at <= v.size();) {
        const size_t comma = std::min(v.find(',', at), v.size());
        const std::string name = v.substr(at, comma - at);
        const std::optional<Aov> aov = parseAov(name);
        if (!aov || *aov == Aov::LightCount)
          return usage("unknown AOV '" + name + "' (expected z, normal, position or albedo)");
        o.aovs.push_back(*aov);
        at = comma + 1;
      }
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      return usage("unknown option " + std::string(a));
    } else if (o.scene.empty()) {
      o.scene = std::string(a);
    } else {
      return usage("more than one scene given");
    }
  }
  if (o.scene.empty()) return usage("no scene given");
  if (o.exr.empty()) return usage("no output given (-o OUT.exr)");
  return 0;
}

std::string statsJson(const Options& o, const Timings& t, const FrameCamera& camera,
                      uint64_t triangles, size_t lights, const std::string& renderer) {
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "{\n  \"renderer\": \"%s\",\n  \"width\": %d,\n  \"height\": %d,\n  \"threads\": %d,\n"
      "  \"triangles\": %llu,\n  \"lights\": %zu,\n  \"warm_frames\": %d,\n"
      "  \"timings_ms\": {\n    \"load\": %.3f,\n    \"context\": %.3f,\n    \"compile\": %.3f,\n"
      "    \"upload\": %.3f,\n    \"targets\": %.3f,\n"
      "    \"first_gbuffer\": %.3f,\n    \"first_lighting\": %.3f,\n"
      "    \"warm_gbuffer\": %.3f,\n    \"warm_gbuffer_min\": %.3f,\n    \"warm_gbuffer_max\": %.3f,\n"
      "    \"warm_lighting\": %.3f,\n    \"readback\": %.3f,\n    \"write_exr\": %.3f,\n"
      "    \"write_png\": %.3f,\n    \"total\": %.3f\n  }\n}\n",
      renderer.c_str(), camera.width, camera.height, o.threads,
      static_cast<unsigned long long>(triangles), lights, o.frames, t.load, t.context, t.compile,
      t.upload, t.targets, t.first_gbuffer, t.first_lighting, t.warm_gbuffer.median, t.warm_gbuffer.min,
      t.warm_gbuffer.max, t.warm_lighting.median, t.readback, t.write_exr, t.write_png, t.total);
  return buf;
}

// The frame and its timings; any error is returned as the exit code.
int run(const Options& o) {
  const Clock::time_point start = Clock::now();
  Timings t;
  std::vector<std::string> warnings;

  // What `tessera render` checks first: the outputs can be written.
  for (const std::string& out : {o.exr, o.png})
    if (!out.empty())
      if (Status s = checkOutputPath(out); !s) return fail(s.error());

  Clock::time_point t0 = Clock::now();
  Expected<LoadedScene> loaded = loadGltf(o.scene);
  if (!loaded) return fail(loaded.error());
  const Scene& scene = loaded->scene;
  warnings = loaded->warnings;
  const Camera camera = scene.camera ? *scene.camera : defaultCamera(sceneBounds(scene));
  Expected<ImageSize> size = resolveImageSize(o.width, o.height, scene.camera ? &camera : nullptr);
  if (!size) return fail(size.error());
  const FrameCamera frame_camera = makeFrameCamera(camera, size->width, size->height);
  t.load = msSince(t0);

  t0 = Clock::now();
  Expected<std::unique_ptr<GlContext>> gl = GlContext::create(o.threads);
  if (!gl) return fail(gl.error());
  t.context = msSince(t0);

  t0 = Clock::now();
  Expected<DeferredPasses> passes = DeferredPasses::create();
  if (!passes) return fail(passes.error());
  t.compile = msSince(t0);

  t0 = Clock::now();
  Expected<GpuScene> gpu = GpuScene::upload(scene, warnings);
  if (!gpu) return fail(gpu.error());
  const GpuLightSet lights = packLights(scene, frame_camera);
  if (lights.default_rig) warnings.push_back("scene has no lights: using the default light rig");
  if (Status s = passes->uploadLights(lights); !s) return fail(s.error());
  glFinish();
  t.upload = msSince(t0);

  t0 = Clock::now();
  Expected<FrameTargets> targets = FrameTargets::create(size->width, size->height);
  if (!targets) return fail(targets.error());
  glFinish();
  t.targets = msSince(t0);

  t0 = Clock::now();
  passes->gbufferPass(*gpu, frame_camera, *targets);
  glFinish();
  t.first_gbuffer = msSince(t0);
  t0 = Clock::now();
  passes->lightingPass(*gpu, frame_camera, *targets);
  glFinish();
  t.first_lighting = msSince(t0);

  std::vector<double> gbuffer_ms, lighting_ms;
  for (int f = 0; f < o.frames; ++f) {
    t0 = Clock::now();
    passes->gbufferPass(*gpu, frame_camera, *targets);
    glFinish();
    gbuffer_ms.push_back(msSince(t0));
    t0 = Clock::now();
    passes->lightingPass(*gpu, frame_camera, *targets);
    glFinish();
    lighting_ms.push_back(msSince(t0));
  }
  t.warm_gbuffer = spread(gbuffer_ms);
  t.warm_lighting = spread(lighting_ms);
  if (Status s = glStatus("rendering the frame"); !s) return fail(s.error());

  t0 = Clock::now();
  RgbaImage beauty;
  if (Status s = passes->readBeauty(*targets, beauty); !s) return fail(s.error());
  t.readback = msSince(t0);

  GBuffer gbuffer;  // empty unless AOVs are asked for: R, G, B, A only, as tessera render's default
  if (!o.aovs.empty())
    if (Status s = passes->readGBufferAovs(*gpu, *targets, gbuffer); !s) return fail(s.error());

  // Written as tessera render writes them: its default compression and PNG
  // encoding, on the frame's threads (it adds header attributes naming the
  // camera and settings, a few hundred bytes, left out here).
  FrameExrOptions exr_options;
  exr_options.exr.threads = o.threads;
  PngWriteOptions png_options;
  png_options.threads = o.threads;
  t0 = Clock::now();
  if (Status s = writeFrameExr(o.exr, beauty, gbuffer, o.aovs, nullptr, std::nullopt, exr_options); !s)
    return fail(s.error());
  t.write_exr = msSince(t0);
  if (!o.png.empty()) {
    t0 = Clock::now();
    if (Status s = writeFramePng(o.png, beauty, DisplaySettings{}, png_options); !s)
      return fail(s.error());
    t.write_png = msSince(t0);
  }
  t.total = msSince(start);

  for (const std::string& w : warnings) std::fprintf(stderr, "tessera_llvmpipe: warning: %s\n", w.c_str());
  if (!o.stats.empty()) {
    const std::string json = statsJson(o, t, frame_camera, gpu->triangles(), lights.lights.size(),
                                       (*gl)->renderer());
    if (Status s = writeStatsJson(o.stats, json); !s) return fail(s.error());
  }
  if (!o.quiet) {
    std::printf("%s, %s, %d threads: %dx%d, %llu triangles, %zu lights\n", (*gl)->renderer().c_str(),
                (*gl)->version().c_str(), o.threads, size->width, size->height,
                static_cast<unsigned long long>(gpu->triangles()), lights.lights.size());
    std::printf("  load %.1f ms, context %.1f ms, compile %.1f ms, upload %.1f ms, targets %.1f ms\n",
                t.load, t.context, t.compile, t.upload, t.targets);
    std::printf("  first frame: G-buffer %.1f ms, lighting %.1f ms\n", t.first_gbuffer,
                t.first_lighting);
    if (o.frames > 0)
      std::printf("  warm (%d frames): G-buffer %.1f ms (%.1f-%.1f), lighting %.1f ms (%.1f-%.1f)\n",
                  o.frames, t.warm_gbuffer.median, t.warm_gbuffer.min, t.warm_gbuffer.max,
                  t.warm_lighting.median, t.warm_lighting.min, t.warm_lighting.max);
    std::printf("  readback %.1f ms, write EXR %.1f ms, PNG %.1f ms, total %.1f ms\n", t.readback,
                t.write_exr, t.write_png, t.total);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (int code = parse(argc, argv, o)) return code;
  return run(o);
}
