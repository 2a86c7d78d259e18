// Whole frames through the public API, as a user renders them: one
// tessera::Renderer on two threads, 1920x1080, the Phong variant, on five
// scenes (bench/bench_scenes.h, bench/many_lights_scene.h):
//
//   TinyTriangles1M     1M triangles of about 2 px: per-triangle cost
//   SphereField240k     400 UV spheres, 240,000 triangles: the ~250k scene
//   SphereField1254k    the same field with 1,254,400 triangles of 1-10 px
//   LightingField258k   the many-light field (258,402 triangles) with 4,096
//                       point and spot lights, tiled culling
//   LargeOverdraw1k     1k big triangles, overdraw about 50
//
// Two measurements per scene, reported apart:
//   First    a fresh Renderer and Frame every iteration: what a one-frame
//            process pays (the arena, the vertex arrays, the bins and the
//            182 MB G-buffer allocated and first touched)
//   Steady   one Renderer and one Frame, one untimed frame first: what every
//            later frame of a sequence costs
// Counters (ms per frame, from Frame::stats): gbuffer_ms (vertex stage +
// bin + raster and resolve), vertex_ms, bin_ms, raster_ms, lighting_ms
// (culling included), cull_ms, alloc_ms (allocating and first touching the
// large buffers, part of the stages) and alloc_MB; the benchmark's own time
// is the whole Renderer::render call. A First iteration frees its Renderer
// and Frame; the allocator unmaps what they held (all but the last 8 MiB
// slab of small blocks), so the next iteration faults its memory in afresh.
//
//   build/bench/tessera_bench_frame --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <cstdlib>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include <tessera/renderer.h>

#include "bench_scenes.h"
#include "many_lights_scene.h"

namespace tessera::bench {
namespace {

constexpr int kThreads = 2;  // performance is measured on two cores

RenderSettings frameSettings() {
  RenderSettings s;
  s.width = kWidth;
  s.height = kHeight;
  s.threads = kThreads;
  return s;
}

struct Totals {
  double gbuffer = 0, vertex = 0, bin = 0, raster = 0, lighting = 0, cull = 0, alloc = 0;
  double alloc_mb = 0;
  void add(const RenderStats& st) {
    alloc += st.alloc_ms;
    alloc_mb += double(st.alloc_bytes) / double(1 << 20);
    gbuffer += st.gbuffer_ms;
    vertex += st.vertex_ms;
    bin += st.bin_ms;
    raster += st.raster_ms;
    lighting += st.lighting_ms;
    cull += st.culling_ms;
  }
  void report(benchmark::State& state, const RenderStats& last) const {
    const double n = double(state.iterations());
    state.counters["gbuffer_ms"] = gbuffer / n;
    state.counters["vertex_ms"] = vertex / n;
    state.counters["bin_ms"] = bin / n;
    state.counters["raster_ms"] = raster / n;
    state.counters["lighting_ms"] = lighting / n;
    state.counters["cull_ms"] = cull / n;
    state.counters["alloc_ms"] = alloc / n;
    state.counters["alloc_MB"] = alloc_mb / n;
    state.counters["triangles/s"] = benchmark::Counter(
        double(last.triangles_in), benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(last.kernel);
  }
};

void fail(benchmark::State& state, const Status& s) {
  state.SkipWithError(s.error().message.c_str());
}

void firstFrame(benchmark::State& state, const Scene& scene) {
  const RenderSettings settings = frameSettings();
  Totals totals;
  RenderStats last;
  for (auto _ : state) {
    Renderer renderer(kThreads);
    Frame frame;
    if (Status s = renderer.render(scene, settings, frame); !s) return fail(state, s);
    totals.add(frame.stats);
    last = frame.stats;
    state.PauseTiming();  // freeing 200 MB is not part of the frame
    frame = Frame{};
    state.ResumeTiming();
  }
  totals.report(state, last);
}

void steadyFrame(benchmark::State& state, const Scene& scene) {
  const RenderSettings settings = frameSettings();
  Renderer renderer(kThreads);
  Frame frame;
  if (Status s = renderer.render(scene, settings, frame); !s) return fail(state, s);
  Totals totals;
  for (auto _ : state) {
    if (Status s = renderer.render(scene, settings, frame); !s) return fail(state, s);
    totals.add(frame.stats);
  }
  totals.report(state, frame.stats);
}

const Scene& tiny() {
  static const Scene s = tinyTriangles();
  return s;
}
const Scene& field240k() {
  static const Scene s = sphereField(20, 25);  // 400 spheres x 25 x 12 x 2 = 240,000 triangles
  return s;
}
const Scene& field1254k() {
  static const Scene s = sphereField(20, 56);  // 400 x 56 x 28 x 2 = 1,254,400 triangles
  return s;
}
const Scene& lightingField() {
  static const Scene s = [] {
    Scene f = fieldScene();
    addFieldLights(f, 4096);
    return f;
  }();
  return s;
}
const Scene& overdraw() {
  static const Scene s = largeOverdraw();
  return s;
}

#define TESSERA_FRAME_BENCH(name, scene)                                            \
  void BM_First_##name(benchmark::State& state) { firstFrame(state, scene()); }    \
  void BM_Steady_##name(benchmark::State& state) { steadyFrame(state, scene()); }  \
  BENCHMARK(BM_First_##name)->Unit(benchmark::kMillisecond)->UseRealTime();        \
  BENCHMARK(BM_Steady_##name)->Unit(benchmark::kMillisecond)->UseRealTime()

TESSERA_FRAME_BENCH(TinyTriangles1M, tiny);
TESSERA_FRAME_BENCH(SphereField240k, field240k);
TESSERA_FRAME_BENCH(SphereField1254k, field1254k);
TESSERA_FRAME_BENCH(LightingField258k, lightingField);
TESSERA_FRAME_BENCH(LargeOverdraw1k, overdraw);

}  // namespace
}  // namespace tessera::bench

BENCHMARK_MAIN();
