// Kernel diagnostics, not user-facing numbers: the lighting kernel's flop
// rate against the machine's FMA peak (bench/fma_peak.h), on the field's
// G-buffer with every light reaching every pixel. BM_LightingKernelDense is
// the kernel alone on 64 fully covered tiles; BM_LightingDense the lighting
// pass (gather and write-back included). Efficiency counts 107 flops per
// evaluation (lighting/shade_tile_kernel.inc). The numbers a user gets are
// tessera_bench_frame's and tessera_bench_lighting's, through the Renderer.
//
//   build/bench/tessera_bench_kernels --benchmark_repetitions=3
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <tessera/frame_camera.h>

#include "core/denormals.h"
#include "fma_peak.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "lighting/lighting_pass.h"
#include "lighting/shade_tile.h"
#include "many_lights_scene.h"

namespace tessera::bench {
namespace {

constexpr int kThreads = 2;  // performance is measured on two cores
constexpr double kFlopsPerEvaluation = 107.0;

tbb::task_arena& arena() {
  static tbb::task_arena a(kThreads);
  return a;
}

struct Field {
  Scene scene;
  FrameCamera camera;
  GBuffer gbuffer;
};

// Rasterized once for every benchmark.
Field& field() {
  static std::unique_ptr<Field> f = [] {
    auto out = std::make_unique<Field>();
    out->scene = fieldScene();
    out->camera = makeFrameCamera(*out->scene.camera, 1920, 1080);
    arena().execute([&] {
      Expected<FrameGeometry> g = buildFrameGeometry(out->scene, out->camera);
      renderGBuffer(*g, out->camera, RasterSettings{}, out->gbuffer);
    });
    return out;
  }();
  return *f;
}

double& fmaPeak() {
  static double peak = 0.0;
  return peak;
}

void BM_FmaPeak(benchmark::State& state) {
  FmaPeak p{0.0, ""};
  for (auto _ : state) arena().execute([&] { p = measureFmaPeak(0.5); });
  fmaPeak() = p.gflops;
  state.counters["GFLOP/s"] = p.gflops;
  state.SetLabel(p.isa);
}

// The dense case: every light reaches every pixel (point lights of range
// 1000 over a 48-unit field), so every counted evaluation is real work and
// the efficiency figure is the kernel's own.
LightSet denseLights(const Field& f, int count) {
  Scene scene = f.scene;
  addFieldLights(scene, count);
  for (Light& l : scene.lights) {
    l.type = LightType::Point;
    l.range = 1000.0f;
    l.attenuation = Vec3(1.0f, 0.0f, 0.0005f);
  }
  return prepareLights(scene.lights, scene.ambient, AmbientMode::Seed);
}

void BM_LightingDense(benchmark::State& state) {
  Field& f = field();
  const LightSet lights = denseLights(f, int(state.range(0)));
  LightingOptions options;
  options.culling = CullingMode::None;
  RgbaImage image;
  LightingStats stats;
  double shade_ms = 0.0;
  for (auto _ : state) {
    arena().execute([&] {
      stats = shadeGBuffer(f.gbuffer, f.camera, lights, ShadingSettings{}, options, image);
    });
    shade_ms += stats.shade_ms;
  }
  const double seconds = shade_ms * 1e-3 / double(state.iterations());
  const double rate = double(stats.light_pixel_evaluations) / seconds;
  state.counters["evals/s"] = rate;
  if (fmaPeak() > 0.0) {
    state.counters["efficiency"] = rate * kFlopsPerEvaluation / (fmaPeak() * 1e9);
  }
  state.SetLabel(std::string(isaName(options.isa)));
}

// The kernel alone in the dense case: the same 256 lights over tiles of the
// field's own G-buffer pixels (64 fully covered 16x16 tiles, gathered once),
// both threads shading tiles in parallel as the pass does, inside the
// pass's flush-to-zero guard. What BM_LightingDense adds to this is the
// pass's gather and write-back.
void BM_LightingKernelDense(benchmark::State& state) {
  Field& f = field();
  const LightSet lights = denseLights(f, int(state.range(0)));
  const LightSoA soa = makeLightSoA(lights);
  std::vector<uint32_t> ids(lights.lights.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = uint32_t(i);
  const GBuffer& gb = f.gbuffer;
  std::vector<std::unique_ptr<TileShadingInput>> tiles;
  for (int ty = 0; ty + 16 <= gb.height && tiles.size() < 64; ty += 16) {
    for (int tx = 0; tx + 16 <= gb.width && tiles.size() < 64; tx += 16) {
      auto in = std::make_unique<TileShadingInput>();
      int n = 0;
      for (int y = ty; y < ty + 16; ++y) {
        for (int x = tx; x < tx + 16; ++x) {
          const size_t p = gb.index(x, y);
          if (!isCovered(gb.visibility[p])) continue;
          const Vec3 pos = gb.position.get(p), v = f.camera.viewDirection(pos);
          in->px[n] = pos.x, in->py[n] = pos.y, in->pz[n] = pos.z;
          in->nx[n] = gb.normal.x[p], in->ny[n] = gb.normal.y[p], in->nz[n] = gb.normal.z[p];
          in->vx[n] = v.x, in->vy[n] = v.y, in->vz[n] = v.z;
          in->alpha[n] = gb.shininess[p];
          ++n;
        }
      }
      if (n < 256) continue;  // fully covered tiles only: every lane is real work
      in->count = 256;
      tiles.push_back(std::move(in));
    }
  }
  const KernelIsa isa = bestKernelIsa();
  tbb::enumerable_thread_specific<std::unique_ptr<TileShadingOutput>> outputs(
      [] { return std::make_unique<TileShadingOutput>(); });
  constexpr int kPasses = 8;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    arena().execute([&] {
      tbb::parallel_for(0, int(tiles.size()) * kPasses, [&](int k) {
        const ScopedFlushDenormals no_denormals;
        shadeTileKernel(isa, KernelOptions{}, *tiles[size_t(k) % tiles.size()], soa, ids.data(),
                        ids.size(), *outputs.local());
      });
    });
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double evals = double(tiles.size()) * kPasses * 256.0 * double(ids.size());
  const double rate = evals * double(state.iterations()) / seconds;
  state.counters["evals/s"] = rate;
  if (fmaPeak() > 0.0) {
    state.counters["efficiency"] = rate * kFlopsPerEvaluation / (fmaPeak() * 1e9);
  }
  state.counters["tiles"] = double(tiles.size());
  state.SetLabel(std::string(isaName(isa)));
}

void registerAll() {
  benchmark::RegisterBenchmark("BM_FmaPeak", BM_FmaPeak)->Iterations(1)->UseRealTime();
  benchmark::RegisterBenchmark("BM_LightingDense", BM_LightingDense)
      ->Arg(256)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_LightingKernelDense", BM_LightingKernelDense)
      ->Arg(256)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace
}  // namespace tessera::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  tessera::bench::registerAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
