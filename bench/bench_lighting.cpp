// The many-light benchmark through the public API: whole frames of the
// ~250k-triangle field (bench/many_lights_scene.h) at 1920x1080 through one
// tessera::Renderer on two threads (steady frames: one untimed frame first),
// for 1 to 1,048,576 point and spot lights, with culling none / tiles /
// clusters.
//
//   build/bench/tessera_bench_lighting --benchmark_repetitions=3
//       (add --benchmark_report_aggregates_only=true for medians only)
//   build/bench/tessera_bench_lighting --write-heatmaps=DIR
//       (the light-count heat maps of the field with 65,536 lights)
//
// The benchmark's time is the whole frame. Counters, per frame, from
// Frame::stats: lighting_ms (the lighting pass, culling included), cull_ms
// (tile bounds + light lists), gbuffer_ms, evals/s (light-pixel evaluations
// per second of lighting_ms, the list length summed over covered pixels),
// lights/px (their average).
//
// The fixed cost of lighting (issue 13, item 5): BM_LightingFixed renders
// steady 1-light frames and, after each, times one streaming read of the
// planes the lighting pass reads (BM_StreamingRead's reduce), so the two
// numbers come from the same run on the same G-buffer; `ratio` is
// lighting_ms / read_ms, the median of the per-frame ratios.
//
//   build/bench/tessera_bench_lighting --benchmark_filter='Fixed|Streaming'
//       --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// (run from the repository root: the room is assets/default/room.gltf,
// --room=PATH for another copy).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/renderer.h>

#include "fixed_cost_scenes.h"
#include "many_lights_scene.h"
#include "streaming_read.h"

namespace tessera::bench {
namespace {

constexpr int kThreads = 2;  // performance is measured on two cores

RenderSettings fieldSettings(CullingMode mode) {
  RenderSettings s;
  s.width = 1920;
  s.height = 1080;
  s.threads = kThreads;
  s.culling = mode;
  return s;
}

void BM_Lighting(benchmark::State& state, CullingMode mode) {
  Scene scene = fieldScene();
  addFieldLights(scene, int(state.range(0)));
  const RenderSettings settings = fieldSettings(mode);
  Renderer renderer(kThreads);
  Frame frame;
  if (Status s = renderer.render(scene, settings, frame); !s) {
    state.SkipWithError(s.error().message.c_str());
    return;
  }
  double lighting_ms = 0.0, cull_ms = 0.0, gbuffer_ms = 0.0;
  for (auto _ : state) {
    if (Status s = renderer.render(scene, settings, frame); !s) {
      state.SkipWithError(s.error().message.c_str());
      return;
    }
    lighting_ms += frame.stats.lighting_ms;
    cull_ms += frame.stats.culling_ms;
    gbuffer_ms += frame.stats.gbuffer_ms;
  }
  const double n = double(state.iterations());
  state.counters["lighting_ms"] = lighting_ms / n;
  state.counters["cull_ms"] = cull_ms / n;
  state.counters["gbuffer_ms"] = gbuffer_ms / n;
  state.counters["evals/s"] =
      double(frame.stats.light_pixel_evaluations) / (lighting_ms / n * 1e-3);
  state.counters["lights/px"] = frame.stats.lights_per_pixel;
  state.SetLabel(frame.stats.kernel);
}

// --- the fixed cost of the 1-light pass -------------------------------------

std::string& roomPath() {
  static std::string path = "assets/default/room.gltf";
  return path;
}

enum class FixedScene { Field, Room, Wall };

// The three 1-light scenes: the field and the wall (bench/fixed_cost_scenes.h)
// and the default room with only its first lamp (default-scene coverage:
// its walls cover the whole frame).
Expected<Scene> fixedScene(FixedScene which) {
  switch (which) {
    case FixedScene::Field: return oneLightField();
    case FixedScene::Room: {
      Expected<LoadedScene> loaded = loadGltf(roomPath());
      if (!loaded) return loaded.error();
      Scene s = std::move(loaded->scene);
      if (s.lights.size() > 1) s.lights.resize(1);
      return s;
    }
    case FixedScene::Wall: return wallScene();
  }
  return wallScene();
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The streaming read alone, on the G-buffer of a rendered frame.
void BM_StreamingRead(benchmark::State& state, FixedScene which) {
  Expected<Scene> scene = fixedScene(which);
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  RenderSettings settings = fieldSettings(CullingMode::Tiles);
  Renderer renderer(kThreads);
  Frame frame;
  if (Status s = renderer.render(*scene, settings, frame); !s) {
    state.SkipWithError(s.error().message.c_str());
    return;
  }
  tbb::task_arena arena(kThreads);
  uint32_t sink = 0;
  for (auto _ : state) arena.execute([&] { sink ^= streamingRead(frame.gbuffer); });
  benchmark::DoNotOptimize(sink);
  state.SetBytesProcessed(int64_t(state.iterations()) *
                          int64_t(streamingReadBytes(frame.gbuffer)));
}

// Steady 1-light frames through the Renderer; after each frame, one
// streaming read of its G-buffer on an arena of the same two threads.
void BM_LightingFixed(benchmark::State& state, FixedScene which, bool light_count) {
  Expected<Scene> scene = fixedScene(which);
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  RenderSettings settings = fieldSettings(CullingMode::Tiles);
  settings.light_count = light_count;
  Renderer renderer(kThreads);
  Frame frame;
  if (Status s = renderer.render(*scene, settings, frame); !s) {
    state.SkipWithError(s.error().message.c_str());
    return;
  }
  tbb::task_arena arena(kThreads);
  std::vector<double> lighting, culling, read, ratio;
  uint32_t sink = 0;
  for (auto _ : state) {
    if (Status s = renderer.render(*scene, settings, frame); !s) {
      state.SkipWithError(s.error().message.c_str());
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    arena.execute([&] { sink ^= streamingRead(frame.gbuffer); });
    read.push_back(msSince(t0));
    lighting.push_back(frame.stats.lighting_ms);
    culling.push_back(frame.stats.culling_ms);
    ratio.push_back(lighting.back() / read.back());
  }
  benchmark::DoNotOptimize(sink);
  size_t covered = 0;
  for (uint32_t v : frame.gbuffer.visibility) covered += isCovered(v) ? 1 : 0;
  state.counters["lighting_ms"] = median(lighting);
  state.counters["cull_ms"] = median(culling);
  state.counters["read_ms"] = median(read);
  state.counters["ratio"] = median(ratio);
  // The fastest frame and read: what a machine shared with other work
  // still shows of the unloaded figures.
  state.counters["lighting_min"] = *std::min_element(lighting.begin(), lighting.end());
  state.counters["read_min"] = *std::min_element(read.begin(), read.end());
  state.counters["covered"] = double(covered) / double(frame.gbuffer.pixelCount());
  state.counters["lights/px"] = frame.stats.lights_per_pixel;
  state.SetLabel(frame.stats.kernel);
}

void registerFixed() {
  const std::pair<const char*, FixedScene> scenes[] = {
      {"field", FixedScene::Field}, {"room", FixedScene::Room}, {"wall", FixedScene::Wall}};
  for (const auto& [name, which] : scenes) {
    benchmark::RegisterBenchmark(("BM_StreamingRead/" + std::string(name)).c_str(),
                                 BM_StreamingRead, which)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    for (bool count : {false, true}) {
      const std::string label = std::string(name) + (count ? "/lightcount" : "");
      benchmark::RegisterBenchmark(("BM_LightingFixed/" + label).c_str(), BM_LightingFixed,
                                   which, count)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
}

void registerAll() {
  registerFixed();
  const long counts[] = {1, 16, 256, 1024, 4096, 16384, 65536, 262144, 1048576};
  for (CullingMode mode : {CullingMode::None, CullingMode::Tiles, CullingMode::Clusters}) {
    for (long n : counts) {
      // Without culling, every pixel evaluates every light: past 4096 lights
      // a frame takes many seconds and tells nothing new.
      if (mode == CullingMode::None && n > 4096) continue;
      const std::string name = "BM_Lighting/" + std::string(cullingName(mode));
      benchmark::RegisterBenchmark(name.c_str(), BM_Lighting, mode)
          ->Arg(n)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->MeasureProcessCPUTime();
    }
  }
}

// --write-heatmaps=DIR: the light-count heat maps of the field with 65,536
// lights for tiles and clusters, instead of benchmarking.
int writeHeatmaps(const std::string& dir) {
  Scene scene = fieldScene();
  addFieldLights(scene, 65536);
  Renderer renderer(kThreads);
  for (CullingMode mode : {CullingMode::Tiles, CullingMode::Clusters}) {
    RenderSettings settings = fieldSettings(mode);
    settings.light_count = true;
    Frame frame;
    if (Status s = renderer.render(scene, settings, frame); !s) {
      std::fprintf(stderr, "%s\n", s.error().message.c_str());
      return 1;
    }
    const std::string name = dir + "/heatmap_65536_" + std::string(cullingName(mode));
    float top = 0.0f;
    for (float c : frame.light_count) top = std::max(top, c);
    std::printf("%s.png: %.1f lights per pixel on average, %.0f at most\n", name.c_str(),
                frame.stats.lights_per_pixel, top);
    if (Status s = writeHeatmapPng(name + ".png", frame.gbuffer, frame.light_count); !s) {
      std::fprintf(stderr, "%s\n", s.error().message.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace
}  // namespace tessera::bench

int main(int argc, char** argv) {
  const std::string heatmaps = "--write-heatmaps=", room = "--room=";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(heatmaps, 0) == 0) return tessera::bench::writeHeatmaps(a.substr(heatmaps.size()));
    if (a.rfind(room, 0) == 0) tessera::bench::roomPath() = a.substr(room.size());
  }
  benchmark::Initialize(&argc, argv);
  tessera::bench::registerAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
