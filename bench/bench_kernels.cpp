// Kernel diagnostics, not user-facing numbers: the lighting kernel's flop
// rate against the machine's FMA peak (bench/fma_peak.h), on the field's
// G-buffer with every light reaching every pixel. BM_LightingKernelDense is
// the kernel alone on 64 fully covered tiles; BM_LightingDense the lighting
// pass (gather and write-back included). Efficiency counts 107 flops per
// evaluation (lighting/shade_tile_kernel.inc). The numbers a user gets are
// tessera_bench_frame's and tessera_bench_lighting's, through the Renderer.
//
//   build/bench/tessera_bench_kernels --benchmark_repetitions=3
//
// BM_LightingParts (issue 13, item 5): the 1-light pass's parts on the field
// and the wall (bench/fixed_cost_scenes.h) at 1080p, each iteration timing
// one streaming read of the planes the pass reads, the tile bounds, the
// light lists, the shading step (gather, kernel, image write) without and
// with the light-count plane, and the image write alone (the pass's tile
// order, streaming and ordinary stores): wall and process-CPU
// milliseconds, medians over the iterations. CPU time is what a machine
// shared with other work still measures well (a descheduled thread costs
// wall time, not CPU time).
//
//   build/bench/tessera_bench_kernels --benchmark_filter=Parts --benchmark_min_time=2
#include <algorithm>
#include <chrono>
#include <ctime>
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
#include "lighting/tile_bounds.h"
#include "lighting/tile_rows.h"
#include "fixed_cost_scenes.h"
#include "many_lights_scene.h"
#include "streaming_read.h"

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
          in->alpha[n] = gb.coefficients(p).shininess;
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

// --- the 1-light pass's parts ----------------------------------------------

struct OneLightFrame {
  Scene scene;
  FrameCamera camera;
  GBuffer gbuffer;
  LightSet lights;
};

OneLightFrame makeOneLightFrame(Scene scene) {
  OneLightFrame f;
  f.scene = std::move(scene);
  f.camera = makeFrameCamera(*f.scene.camera, 1920, 1080);
  arena().execute([&] {
    Expected<FrameGeometry> g = buildFrameGeometry(f.scene, f.camera);
    renderGBuffer(*g, f.camera, RasterSettings{}, f.gbuffer);
  });
  f.lights = prepareLights(f.scene.lights, f.scene.ambient, AmbientMode::Seed);
  return f;
}

OneLightFrame& oneLightFrame(bool wall) {
  static std::unique_ptr<OneLightFrame> field, wall_frame;
  std::unique_ptr<OneLightFrame>& f = wall ? wall_frame : field;
  if (!f) f = std::make_unique<OneLightFrame>(makeOneLightFrame(wall ? wallScene() : oneLightField()));
  return *f;
}

// Wall and process-CPU time of one call.
struct PartTime {
  double wall_ms, cpu_ms;
};
double processCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}
template <class F>
PartTime timed(F&& f) {
  const double cpu0 = processCpuMs();
  const auto t0 = std::chrono::steady_clock::now();
  arena().execute(f);
  const double wall =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return PartTime{wall, processCpuMs() - cpu0};
}

// The image write alone: every tile's rows of R, G, B, A in the pass's
// order, from a tile row of constants, with streaming or ordinary stores.
void writeImageTiles(const LightingTileGrid& grid, bool streaming, RgbaImage& image) {
  alignas(64) float row[kMaxTileSide];
  std::fill_n(row, kMaxTileSide, 0.5f);
  tbb::parallel_for(tbb::blocked_range<int>(0, grid.count()), [&](const tbb::blocked_range<int>& r) {
    for (int tile = r.begin(); tile < r.end(); ++tile) {
      const int x0 = (tile % grid.tiles_x) * grid.tile, y0 = (tile / grid.tiles_x) * grid.tile;
      const int w = std::min(grid.width, x0 + grid.tile) - x0;
      for (int y = y0; y < std::min(grid.height, y0 + grid.tile); ++y) {
        const size_t p = size_t(y) * size_t(grid.width) + size_t(x0);
        for (Plane<float>* c : {&image.r, &image.g, &image.b, &image.a}) {
          if (streaming) {
            storeRowStreaming(c->data() + p, row, w);
          } else {
            std::memcpy(c->data() + p, row, size_t(w) * sizeof(float));
          }
        }
      }
    }
    streamFence();
  });
}

// Software prefetches of `rows` rows of `row_bytes` bytes, `stride_bytes` apart.
void prefetchRows(const void* first, size_t stride_bytes, int rows, size_t row_bytes) {
  const char* row = static_cast<const char*>(first);
  for (int y = 0; y < rows; ++y, row += stride_bytes) {
    const uintptr_t begin = reinterpret_cast<uintptr_t>(row) & ~uintptr_t(kCacheLine - 1);
    for (uintptr_t line = begin; line < reinterpret_cast<uintptr_t>(row) + row_bytes;
         line += kCacheLine)
      __builtin_prefetch(reinterpret_cast<const void*>(line), 0, 3);
  }
}

// The same planes as the streaming read, read in the shading step's order:
// tile by tile, each tile's rows of every plane. What it costs more than
// the streaming read is the price of the row-major layout for a tile-order
// pass (a tile-major layout would read like the streaming one).
uint32_t tileOrderRead(const GBuffer& gb, const LightingTileGrid& grid, int ahead) {
  const std::vector<const uint32_t*> planes = planesLightingReads(gb);
  const size_t stride = size_t(grid.width) * sizeof(float);
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, grid.count()), uint32_t(0),
      [&](const tbb::blocked_range<int>& r, uint32_t acc) {
        for (int tile = r.begin(); tile < r.end(); ++tile) {
          const int x0 = (tile % grid.tiles_x) * grid.tile, y0 = (tile / grid.tiles_x) * grid.tile;
          const int x1 = std::min(grid.width, x0 + grid.tile);
          const int y1 = std::min(grid.height, y0 + grid.tile);
          if (ahead > 0 && tile + ahead < r.end()) {
            const int t = tile + ahead;
            const int ax0 = (t % grid.tiles_x) * grid.tile, ay0 = (t / grid.tiles_x) * grid.tile;
            for (const uint32_t* plane : planes)
              prefetchRows(plane + size_t(ay0) * size_t(grid.width) + size_t(ax0), stride,
                           std::min(grid.height, ay0 + grid.tile) - ay0,
                           size_t(std::min(grid.width, ax0 + grid.tile) - ax0) * sizeof(float));
          }
          for (const uint32_t* plane : planes) {
            uint32_t sum = 0;
            for (int y = y0; y < y1; ++y) {
              const uint32_t* row = plane + size_t(y) * size_t(grid.width);
              for (int x = x0; x < x1; ++x) sum += row[x];
            }
            acc ^= sum;
          }
        }
        return acc;
      },
      [](uint32_t a, uint32_t b) { return a ^ b; });
}

// Strips of tile rows in chunks of `chunk` tiles: each plane's rows of a
// chunk read as runs of chunk * 16 pixels.
uint32_t chunkOrderRead(const GBuffer& gb, const LightingTileGrid& grid, int chunk) {
  const std::vector<const uint32_t*> planes = planesLightingReads(gb);
  const int chunks_x = (grid.tiles_x + chunk - 1) / chunk;
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, grid.tiles_y * chunks_x), uint32_t(0),
      [&](const tbb::blocked_range<int>& r, uint32_t acc) {
        for (int c = r.begin(); c < r.end(); ++c) {
          const int x0 = (c % chunks_x) * chunk * grid.tile, y0 = (c / chunks_x) * grid.tile;
          const int x1 = std::min(grid.width, x0 + chunk * grid.tile);
          const int y1 = std::min(grid.height, y0 + grid.tile);
          for (const uint32_t* plane : planes) {
            uint32_t sum = 0;
            for (int y = y0; y < y1; ++y) {
              const uint32_t* row = plane + size_t(y) * size_t(grid.width);
              for (int x = x0; x < x1; ++x) sum += row[x];
            }
            acc ^= sum;
          }
        }
        return acc;
      },
      [](uint32_t a, uint32_t b) { return a ^ b; });
}

// Bands of `rows` rows: each plane's band (contiguous) either copied into a
// scratch and the tiles read from it, or touched one word a line and the
// tiles read from the G-buffer.
uint32_t bandRead(const GBuffer& gb, const LightingTileGrid& grid, int rows, bool copy) {
  const std::vector<const uint32_t*> planes = planesLightingReads(gb);
  const int np = int(planes.size());
  const int bands = (grid.height + rows - 1) / rows;
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, bands), uint32_t(0),
      [&](const tbb::blocked_range<int>& r, uint32_t acc) {
        thread_local std::vector<uint32_t> scratch;
        const size_t band = size_t(rows) * size_t(grid.width);
        scratch.resize(band * size_t(np));
        for (int b = r.begin(); b < r.end(); ++b) {
          const int y0 = b * rows, y1 = std::min(grid.height, y0 + rows);
          const size_t n = size_t(y1 - y0) * size_t(grid.width);
          const uint32_t* src[32];
          for (int k = 0; k < np; ++k) {
            const uint32_t* p = planes[size_t(k)] + size_t(y0) * size_t(grid.width);
            if (copy) {
              std::memcpy(scratch.data() + band * size_t(k), p, n * 4);
              src[k] = scratch.data() + band * size_t(k);
            } else {
              uint32_t t = 0;
              for (size_t i = 0; i < n; i += 16) t += p[i];
              acc ^= t;
              src[k] = p;
            }
          }
          for (int tx = 0; tx < grid.tiles_x; ++tx) {
            for (int k = 0; k < np; ++k) {
              uint32_t sum = 0;
              for (int y = 0; y < y1 - y0; ++y)
                for (int x = tx * 16; x < tx * 16 + 16; ++x) sum += src[k][size_t(y) * size_t(grid.width) + size_t(x)];
              acc ^= sum;
            }
          }
        }
        return acc;
      },
      [](uint32_t a, uint32_t b) { return a ^ b; });
}

void BM_LightingParts(benchmark::State& state, bool wall) {
  OneLightFrame& f = oneLightFrame(wall);
  const GBuffer& gb = f.gbuffer;
  LightingOptions options;
  const LightingTileGrid grid(gb.width, gb.height, options.tile_size);
  std::vector<TileDepthBounds> bounds;
  TileLightLists lists;
  LightingPass pass;
  RgbaImage image;
  image.resizeUninitialized(gb.width, gb.height);
  Plane<float> light_count;
  const char* const names[] = {"read",        "read_tiles",   "read_tiles_pf", "read_c16",
                               "read_strips", "band_copy",    "band_touch",    "bounds",
                               "lists",       "shade",        "shade+count",   "write_stream",
                               "write_plain"};
  constexpr int kParts = 13;
  std::vector<double> wall_ms[kParts], cpu_ms[kParts];
  uint32_t sink = 0;
  arena().execute([&] { pass.prepare(gb, f.camera, f.lights, options); });
  for (auto _ : state) {
    const PartTime t[kParts] = {
        timed([&] { sink ^= streamingRead(gb); }),
        timed([&] { sink ^= tileOrderRead(gb, grid, 0); }),
        timed([&] { sink ^= tileOrderRead(gb, grid, 2); }),
        timed([&] { sink ^= chunkOrderRead(gb, grid, 16); }),
        timed([&] { sink ^= chunkOrderRead(gb, grid, grid.tiles_x); }),
        timed([&] { sink ^= bandRead(gb, grid, 4, true); }),
        timed([&] { sink ^= bandRead(gb, grid, 4, false); }),
        timed([&] { computeTileDepthBounds(gb, grid, options.isa, false, bounds); }),
        timed([&] {
          buildTileLightLists(f.lights, f.camera, grid, bounds, options.culling, options.isa,
                              lists);
        }),
        timed([&] { pass.shade(ShadingSettings{}, false, image); }),
        timed([&] { pass.shade(ShadingSettings{}, false, image, &light_count); }),
        timed([&] { writeImageTiles(grid, true, image); }),
        timed([&] { writeImageTiles(grid, false, image); }),
    };
    for (int k = 0; k < kParts; ++k) {
      wall_ms[k].push_back(t[k].wall_ms);
      cpu_ms[k].push_back(t[k].cpu_ms);
    }
  }
  benchmark::DoNotOptimize(sink);
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  for (int k = 0; k < kParts; ++k) {
    state.counters[std::string(names[k]) + "_ms"] = median(wall_ms[k]);
    state.counters[std::string(names[k]) + "_cpu"] = median(cpu_ms[k]);
  }
  state.SetLabel(std::string(isaName(options.isa)));
}

void registerAll() {
  benchmark::RegisterBenchmark("BM_LightingParts/field", BM_LightingParts, false)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_LightingParts/wall", BM_LightingParts, true)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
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
