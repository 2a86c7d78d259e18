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
#include <algorithm>
#include <cstdio>
#include <string>

#include <benchmark/benchmark.h>

#include <tessera/output.h>
#include <tessera/renderer.h>

#include "many_lights_scene.h"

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

void registerAll() {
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
  const std::string heatmaps = "--write-heatmaps=";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(heatmaps, 0) == 0) return tessera::bench::writeHeatmaps(a.substr(heatmaps.size()));
  }
  benchmark::Initialize(&argc, argv);
  tessera::bench::registerAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
