// Loading glTF files through the public API (tessera::loadGltf), as the CLI
// does before its first frame. The files are given on the command line, so
// the same binary times the many-light scenes (bench/many_lights_gltf.cpp
// writes them) and any model:
//
//   build/bench/tessera_bench_load --scene=/tmp/lights65k.gltf --scene=Duck.gltf
//       --benchmark_repetitions=5 --benchmark_report_aggregates_only   (one line)
//   build/bench/tessera_bench_load --load-once=/tmp/lights262k.gltf
//
// --load-once loads one file once and prints what it holds and how long it
// took, for measuring the process as a whole (/usr/bin/time -f %M gives the
// peak resident memory of a program that only loads). Counters: lights,
// nodes, MB_per_s (the file's size over the load time).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <tessera/gltf.h>

namespace {

void loadScene(benchmark::State& state, const std::string& path) {
  const double bytes = static_cast<double>(std::filesystem::file_size(path));
  size_t lights = 0, nodes = 0;
  for (auto _ : state) {
    tessera::Expected<tessera::LoadedScene> loaded = tessera::loadGltf(path);
    if (!loaded) {
      state.SkipWithError(loaded.error().message.c_str());
      return;
    }
    lights = loaded->scene.lights.size();
    nodes = loaded->scene.nodes.size();
    benchmark::DoNotOptimize(loaded->scene.lights.data());
  }
  state.counters["lights"] = static_cast<double>(lights);
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["MB_per_s"] = benchmark::Counter(
      bytes / 1e6 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

int loadOnce(const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  tessera::Expected<tessera::LoadedScene> loaded = tessera::loadGltf(path);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
    return 3;
  }
  std::printf("%s: %zu lights, %zu nodes, %zu meshes in %.1f ms\n", path.c_str(),
              loaded->scene.lights.size(), loaded->scene.nodes.size(), loaded->scene.meshes.size(),
              ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> scenes;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--scene=", 8) == 0) {
      scenes.emplace_back(argv[i] + 8);
    } else if (std::strncmp(argv[i], "--load-once=", 12) == 0) {
      return loadOnce(argv[i] + 12);
    } else {
      rest.push_back(argv[i]);
    }
  }
  for (const std::string& path : scenes)
    benchmark::RegisterBenchmark(
        ("Load/" + std::filesystem::path(path).filename().string()).c_str(),
        [path](benchmark::State& state) { loadScene(state, path); })
        ->Unit(benchmark::kMillisecond)
        ->MeasureProcessCPUTime()
        ->UseRealTime();
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (scenes.empty()) {
    std::fprintf(stderr, "tessera_bench_load: give the files to load with --scene=PATH\n");
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
