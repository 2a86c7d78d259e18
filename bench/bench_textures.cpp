// The textured G-buffer against the untextured one, through the public API:
// DamagedHelmet (the shared sample models, ../shared/assets) at 1920x1080
// on two threads, loaded by loadGltf, rendered by one tessera::Renderer.
//
//   Textured   the model as loaded: base colour, metallic-roughness,
//              emissive and normal textures (2048x2048 each, mip-mapped)
//   Factors    the same scene with every material's textures removed: the
//              same factors, geometry and camera
//
// Three measurements per scene:
//   First    a fresh Renderer and Frame every iteration (what a one-frame
//            process pays: allocation and first touch included)
//   Steady   one Renderer and Frame, one untimed frame first
//   Paired   (one benchmark for both) a Textured and a Factors frame in
//            turn, each in its own warm Renderer and Frame; counters are
//            the median gbuffer_ms of each and their ratio, so machine
//            drift falls on both sides alike, and the fastest frame of each
//            and their ratio (on a loaded machine, the least disturbed)
// Counters: gbuffer_ms (Frame::stats, vertex stage + bin + raster and
// resolve), raster_ms (raster and resolve); the benchmark's own time is the
// whole Renderer::render call.
//
//   build/bench/tessera_bench_textures --benchmark_repetitions=5 --benchmark_report_aggregates_only
//
// TESSERA_ASSETS overrides the folder holding DamagedHelmet/DamagedHelmet.glb.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <tessera/gltf.h>
#include <tessera/renderer.h>

namespace tessera::bench {
namespace {

constexpr int kThreads = 2;  // performance is measured on two cores
constexpr int kWidth = 1920, kHeight = 1080;

RenderSettings frameSettings() {
  RenderSettings s;
  s.width = kWidth;
  s.height = kHeight;
  s.threads = kThreads;
  return s;
}

std::filesystem::path helmetPath() {
  const char* env = std::getenv("TESSERA_ASSETS");
  const std::filesystem::path assets = env ? env : TESSERA_BENCH_ASSETS;
  return assets / "DamagedHelmet" / "DamagedHelmet.glb";
}

struct Helmet {
  Scene textured, factors;
  std::string error;
};

const Helmet& helmet() {
  static const Helmet h = [] {
    Helmet out;
    Expected<LoadedScene> loaded = loadGltf(helmetPath());
    if (!loaded.ok()) {
      out.error = loaded.error().message;
      return out;
    }
    out.textured = loaded->scene;
    out.factors = loaded->scene;
    for (Material& m : out.factors.materials) {
      m.base_color_texture = TextureRef{};
      m.metallic_roughness_texture = TextureRef{};
      m.emissive_texture = TextureRef{};
      m.normal_texture = TextureRef{};
    }
    return out;
  }();
  return h;
}

void fail(benchmark::State& state, const std::string& message) {
  state.SkipWithError(message.c_str());
}

void firstFrame(benchmark::State& state, bool textured) {
  const Helmet& h = helmet();
  if (!h.error.empty()) return fail(state, h.error);
  const Scene& scene = textured ? h.textured : h.factors;
  const RenderSettings settings = frameSettings();
  double gbuffer = 0, raster = 0;
  for (auto _ : state) {
    Renderer renderer(kThreads);
    Frame frame;
    if (Status s = renderer.render(scene, settings, frame); !s) return fail(state, s.error().message);
    gbuffer += frame.stats.gbuffer_ms;
    raster += frame.stats.raster_ms;
    state.PauseTiming();  // freeing 200 MB is not part of the frame
    frame = Frame{};
    state.ResumeTiming();
  }
  state.counters["gbuffer_ms"] = gbuffer / double(state.iterations());
  state.counters["raster_ms"] = raster / double(state.iterations());
}

void steadyFrame(benchmark::State& state, bool textured) {
  const Helmet& h = helmet();
  if (!h.error.empty()) return fail(state, h.error);
  const Scene& scene = textured ? h.textured : h.factors;
  const RenderSettings settings = frameSettings();
  Renderer renderer(kThreads);
  Frame frame;
  if (Status s = renderer.render(scene, settings, frame); !s) return fail(state, s.error().message);
  double gbuffer = 0, raster = 0;
  for (auto _ : state) {
    if (Status s = renderer.render(scene, settings, frame); !s) return fail(state, s.error().message);
    gbuffer += frame.stats.gbuffer_ms;
    raster += frame.stats.raster_ms;
  }
  state.counters["gbuffer_ms"] = gbuffer / double(state.iterations());
  state.counters["raster_ms"] = raster / double(state.iterations());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

void pairedFrames(benchmark::State& state) {
  const Helmet& h = helmet();
  if (!h.error.empty()) return fail(state, h.error);
  const RenderSettings settings = frameSettings();
  Renderer with(kThreads), without(kThreads);
  Frame frame_with, frame_without;
  if (Status s = with.render(h.textured, settings, frame_with); !s) return fail(state, s.error().message);
  if (Status s = without.render(h.factors, settings, frame_without); !s)
    return fail(state, s.error().message);
  std::vector<double> textured, factors;
  for (auto _ : state) {
    if (Status s = with.render(h.textured, settings, frame_with); !s) return fail(state, s.error().message);
    if (Status s = without.render(h.factors, settings, frame_without); !s)
      return fail(state, s.error().message);
    textured.push_back(frame_with.stats.gbuffer_ms);
    factors.push_back(frame_without.stats.gbuffer_ms);
  }
  const double t = median(textured), f = median(factors);
  state.counters["textured_gbuffer_ms"] = t;
  state.counters["factors_gbuffer_ms"] = f;
  state.counters["ratio"] = f > 0 ? t / f : 0.0;
  // The fastest frame of each: on a shared machine the least disturbed.
  const double tmin = *std::min_element(textured.begin(), textured.end());
  const double fmin = *std::min_element(factors.begin(), factors.end());
  state.counters["textured_min_ms"] = tmin;
  state.counters["factors_min_ms"] = fmin;
  state.counters["ratio_of_min"] = fmin > 0 ? tmin / fmin : 0.0;
}

void BM_First_Textured(benchmark::State& state) { firstFrame(state, true); }
void BM_First_Factors(benchmark::State& state) { firstFrame(state, false); }
void BM_Steady_Textured(benchmark::State& state) { steadyFrame(state, true); }
void BM_Steady_Factors(benchmark::State& state) { steadyFrame(state, false); }
void BM_Paired_Steady(benchmark::State& state) { pairedFrames(state); }

BENCHMARK(BM_First_Textured)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_First_Factors)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Steady_Textured)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Steady_Factors)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Paired_Steady)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace tessera::bench

BENCHMARK_MAIN();
