// Writing a rendered frame, as the CLI writes it, through the public API:
// the default scene (assets/default/room.gltf) rendered once at 1920x1080 on
// two threads, then written again and again on two threads (the frame's).
//
//   Exr/<compression>/<float|half>   the README command's EXR: R, G, B, A
//   Layout/<files|parts|layers>/<compression>/<float|half>
//                                    phong, flat and toon with the z, normal,
//                                    position and albedo AOVs: three files with
//                                    the AOVs repeated, or one multi-part or
//                                    layered file holding each once
//   Png/<bits>/<filter>/<level>      the PNG, every filter and zlib level
// Counters: bytes (the files' size), cpu_ms (the process's CPU time per
// write, every thread); ms per write is the benchmark's (wall) time.
// The files go to $TMPDIR (or /tmp) and are removed.
//
//   build/bench/tessera_bench_output --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/renderer.h>

namespace tessera::bench {
namespace {

namespace fs = std::filesystem;

constexpr int kThreads = 2;  // performance is measured on two cores

fs::path scratch() {
  const char* tmp = std::getenv("TMPDIR");
  fs::path dir = fs::path(tmp && *tmp ? tmp : "/tmp") /
                 ("tessera-bench-output-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// The rendered frame every benchmark writes, made once.
const Frame& frame() {
  static const Frame f = [] {
    Expected<LoadedScene> scene = loadGltf(TESSERA_DEFAULT_SCENE);
    if (!scene) {
      std::fprintf(stderr, "%s\n", scene.error().message.c_str());
      std::exit(1);
    }
    RenderSettings s;
    s.width = 1920;
    s.height = 1080;
    s.threads = kThreads;
    s.variants = {ShadingVariant::Phong, ShadingVariant::Flat, ShadingVariant::Toon};
    Renderer renderer(kThreads);
    Frame out;
    if (Status st = renderer.render(scene->scene, s, out); !st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      std::exit(1);
    }
    return out;
  }();
  return f;
}

// CPU seconds of the whole process (every thread): on a shared machine the
// work a write costs, which wall time only shows when the cores are free.
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec));
}

// Reports cpu_ms per iteration from the process's CPU time over the loop.
struct CpuCounter {
  benchmark::State& state;
  double start = processCpuMs();
  ~CpuCounter() {
    state.counters["cpu_ms"] = (processCpuMs() - start) / double(std::max<int64_t>(1, state.iterations()));
  }
};

uintmax_t sizeOf(const fs::path& p) {
  std::error_code ec;
  const uintmax_t n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

FrameExrOptions exrOptions(ExrCompression c, bool half) {
  FrameExrOptions o;
  o.exr.compression = c;
  o.exr.threads = kThreads;
  o.exr.attributes.camera = exrCamera(frame().camera);
  o.half = half;
  return o;
}

void exrBeauty(benchmark::State& state, ExrCompression c, bool half) {
  const Frame& f = frame();
  const fs::path path = scratch() / "beauty.exr";
  const FrameExrOptions o = exrOptions(c, half);
  CpuCounter cpu{state};
  for (auto _ : state) {
    if (Status s = writeFrameExr(path, f.images[0].image, f.gbuffer, {}, nullptr, {}, o); !s)
      return state.SkipWithError(s.error().message.c_str());
  }
  state.counters["bytes"] = double(sizeOf(path));
  fs::remove(path);
}

void exrLayout(benchmark::State& state, ExrLayout layout, ExrCompression c, bool half) {
  const Frame& f = frame();
  const std::vector<Aov> aovs = {Aov::Depth, Aov::Normal, Aov::Position, Aov::Albedo};
  const FrameExrOptions o = exrOptions(c, half);
  const fs::path dir = scratch();
  uintmax_t bytes = 0;
  CpuCounter cpu{state};
  for (auto _ : state) {
    bytes = 0;
    if (layout == ExrLayout::Files) {
      for (const VariantImage& vi : f.images) {
        const fs::path p = dir / ("frame." + std::string(variantName(vi.variant)) + ".exr");
        if (Status s = writeFrameExr(p, vi.image, f.gbuffer, aovs, nullptr, {}, o); !s)
          return state.SkipWithError(s.error().message.c_str());
        bytes += sizeOf(p);
      }
    } else {
      const fs::path p = dir / "frame.exr";
      if (Status s = writeFrameExrs(p, f, aovs, layout, o); !s)
        return state.SkipWithError(s.error().message.c_str());
      bytes += sizeOf(p);
    }
  }
  state.counters["bytes"] = double(bytes);
}

void png(benchmark::State& state, int bits, PngFilter filter, int level) {
  const Frame& f = frame();
  const fs::path path = scratch() / "beauty.png";
  DisplaySettings display;
  display.bits = bits;
  PngWriteOptions o;
  o.threads = kThreads;
  o.filter = filter;
  o.zlib_level = level;
  CpuCounter cpu{state};
  for (auto _ : state) {
    if (Status s = writeFramePng(path, f.images[0].image, display, o); !s)
      return state.SkipWithError(s.error().message.c_str());
  }
  state.counters["bytes"] = double(sizeOf(path));
  fs::remove(path);
}

const ExrCompression kCompressions[] = {ExrCompression::None, ExrCompression::Rle,
                                        ExrCompression::Zips, ExrCompression::Zip,
                                        ExrCompression::Piz,  ExrCompression::Dwaa,
                                        ExrCompression::Dwab};

void registerAll() {
  for (ExrCompression c : kCompressions) {
    for (bool half : {false, true}) {
      const std::string name = "Exr/" + std::string(exrCompressionName(c)) +
                               (half ? "/half" : "/float");
      benchmark::RegisterBenchmark(name.c_str(), exrBeauty, c, half)
          ->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  }
  for (ExrLayout layout : {ExrLayout::Files, ExrLayout::Parts, ExrLayout::Layers}) {
    for (ExrCompression c : {ExrCompression::Rle, ExrCompression::Zip, ExrCompression::Piz}) {
      for (bool half : {false, true}) {
        const std::string name = "Layout/" + std::string(exrLayoutName(layout)) + "/" +
                                 std::string(exrCompressionName(c)) + (half ? "/half" : "/float");
        benchmark::RegisterBenchmark(name.c_str(), exrLayout, layout, c, half)
            ->Unit(benchmark::kMillisecond)->UseRealTime();
      }
    }
  }
  for (int bits : {8, 16}) {
    for (PngFilter filter : {PngFilter::None, PngFilter::Sub, PngFilter::Up, PngFilter::Average,
                             PngFilter::Paeth, PngFilter::Adaptive}) {
      for (int level : {1, 2, 3, 6}) {
        const std::string name = "Png/" + std::to_string(bits) + "/" +
                                 std::string(pngFilterName(filter)) + "/" + std::to_string(level);
        benchmark::RegisterBenchmark(name.c_str(), png, bits, filter, level)
            ->Unit(benchmark::kMillisecond)->UseRealTime();
      }
    }
  }
}

}  // namespace
}  // namespace tessera::bench

int main(int argc, char** argv) {
  tessera::bench::registerAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove_all(tessera::bench::scratch(), ec);
  return 0;
}
