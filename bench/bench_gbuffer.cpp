// The G-buffer pass alone (vertex stage, bin, raster, resolve) on two
// threads (a oneTBB arena pins the worker count), at 1920x1080, on five
// loads that stress different parts of the rasterizer:
//
//   TinyTriangles1M     1M triangles of about 2 px each (a jittered grid):
//                       per-triangle cost, the small-triangle path
//   SphereField240k     400 UV spheres of 25 x 12 quads, 240,000 triangles:
//                       the issue's ~250k-triangle scene (fresh-buffer and
//                       reference-walk variants below use it too)
//   SphereField1254k    the same field with 56 x 28 quads per sphere,
//                       1,254,400 triangles of 1-10 px (named SphereField250k
//                       in earlier results, whose triangle count was wrong)
//   LightingField258k   the many-light benchmark's scene (bench/many_lights_scene.h:
//                       ground plane, spheres, boxes, 258,402 triangles), the
//                       "field-like scene" whose llvmpipe G-buffer pass issue 5
//                       quotes (about 0.1 s on two threads)
//   LargeOverdraw1k     1k triangles of 1/60 to 1/5 of the screen at random
//                       depths (overdraw about 50): the block walk and depth test
//
// Counters: triangles/s (triangles in), pixels/s (image pixels), fragments/s
// (samples inside a triangle, before the depth test), and each stage's time
// per frame in ms. single_thread bounds the fraction of the pass's wall time
// during which only one of the two threads had work (gbuffer/pass_clock.h);
// cpu_ms is the pass's thread CPU time summed over both threads, which stays
// meaningful when other processes share the cores (wall time does not).
// Frames reuse one FrameGeometry, one GBufferPass (its bin arena) and one
// G-buffer. Variants:
// FreshGBuffer allocates (and first touches) the 182 MB G-buffer and the
// vertex arrays every frame, as a one-frame CLI run does; FreshBins bins into
// a fresh arena (renderGBuffer) from fresh vertex arrays every frame;
// Reference uses the per-pixel reference walk (and the scalar resolve)
// instead of the SIMD kernels. bin_cpu_ms is binning's share of cpu_ms.
//
//   build/bench/tessera_bench_gbuffer --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include <benchmark/benchmark.h>
#include <glm/gtc/matrix_transform.hpp>
#include <tbb/task_arena.h>

#include <tessera/frame_camera.h>
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "many_lights_scene.h"

namespace tessera {
namespace {

constexpr int kThreads = 2;  // performance is measured on two cores
constexpr int kWidth = 1920, kHeight = 1080;

Camera lookingDownZ() {
  Camera c;
  c.yfov = 1.0471975512f;  // 60 degrees
  c.znear = 0.1f;
  c.camera_to_world = Mat4(1.0f);
  return c;
}

// A 1000 x 500 grid of jittered quads (two triangles each) filling the view
// at distance 2, gently rippled in depth: 1M triangles of about 2 px.
Scene tinyTriangles() {
  Scene s;
  s.materials.push_back(phongMaterial(Vec3(0.7f), Vec3(0.3f), 32.0f));
  Mesh m;
  constexpr int kCols = 1000, kRows = 500;
  const float half_h = 2.0f * std::tan(0.5f * 1.0471975512f);
  const float half_w = half_h * float(kWidth) / float(kHeight);
  std::mt19937 rng(5u);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  for (int r = 0; r <= kRows; ++r) {
    for (int c = 0; c <= kCols; ++c) {
      const bool border = r == 0 || c == 0 || r == kRows || c == kCols;
      const float u = (float(c) + (border ? 0.0f : jitter(rng))) / kCols;
      const float v = (float(r) + (border ? 0.0f : jitter(rng))) / kRows;
      const float x = (2.0f * u - 1.0f) * half_w, y = (2.0f * v - 1.0f) * half_h;
      m.positions.push_back(Vec3(x, y, -2.0f + 0.05f * std::sin(9.0f * x) * std::cos(7.0f * y)));
      m.normals.push_back(Vec3(0, 0, 1));
    }
  }
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const uint32_t a = uint32_t(r * (kCols + 1) + c), b = a + uint32_t(kCols + 1);
      m.indices.insert(m.indices.end(), {a, a + 1, b + 1, a, b + 1, b});
    }
  }
  s.meshes.push_back(std::move(m));
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  s.camera = lookingDownZ();
  return s;
}

// A grid of UV spheres over a ground plane.
Scene sphereField(int spheres_per_side, int segments) {
  Scene s;
  s.materials.push_back(phongMaterial(Vec3(0.7f), Vec3(0.3f), 32.0f, Vec3(0.7f)));
  Mesh sphere;
  const int rings = segments / 2;
  for (int r = 0; r <= rings; ++r) {
    for (int g = 0; g <= segments; ++g) {
      const float theta = kPi * float(r) / float(rings), phi = 2.0f * kPi * float(g) / float(segments);
      const Vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      sphere.positions.push_back(n);
      sphere.normals.push_back(n);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int g = 0; g < segments; ++g) {
      const uint32_t a = uint32_t(r * (segments + 1) + g), b = a + uint32_t(segments + 1);
      sphere.indices.insert(sphere.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  }
  s.meshes.push_back(sphere);
  for (int i = 0; i < spheres_per_side; ++i) {
    for (int j = 0; j < spheres_per_side; ++j) {
      Mat4 m(0.4f);
      m[3] = Vec4(float(i) - spheres_per_side / 2.0f, 0.4f, -float(j), 1.0f);
      s.instances.push_back(MeshInstance{0, m});
    }
  }
  Camera c;
  c.yfov = 0.9f;
  c.znear = 0.1f;
  c.camera_to_world = glm::inverse(glm::lookAt(Vec3(0, 6, 6), Vec3(0, 0, -8), Vec3(0, 1, 0)));
  s.camera = c;
  return s;
}

// 1k big double-sided triangles at random depths in front of the camera.
Scene largeOverdraw() {
  Scene s;
  Material m = phongMaterial(Vec3(0.5f, 0.6f, 0.7f), Vec3(0.3f), 16.0f);
  m.double_sided = true;
  s.materials.push_back(m);
  Mesh mesh;
  std::mt19937 rng(11u);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), size(0.2f, 0.6f), depth(3.0f, 12.0f);
  const float half_h = std::tan(0.5f * 1.0471975512f), half_w = half_h * float(kWidth) / kHeight;
  for (int t = 0; t < 1000; ++t) {
    const float z = depth(rng), r = size(rng);
    const Vec2 c(u(rng) * half_w * 0.6f, u(rng) * half_h * 0.6f);
    for (int k = 0; k < 3; ++k) {
      const float a = 2.0f * kPi * (float(k) + 0.3f * u(rng)) / 3.0f;
      const Vec2 p = c + r * Vec2(std::cos(a) * half_w, std::sin(a) * half_h);
      mesh.indices.push_back(uint32_t(mesh.positions.size()));
      mesh.positions.push_back(Vec3(p * z, -z + 0.5f * u(rng)));
      mesh.normals.push_back(Vec3(0, 0, 1));
    }
  }
  s.meshes.push_back(std::move(mesh));
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  s.camera = lookingDownZ();
  return s;
}

// What a frame allocates afresh (see the variants above).
enum class Reuse { Both, FreshGBuffer, FreshBins };

void runGBuffer(benchmark::State& state, const Scene& scene, Reuse reuse,
                raster::RasterIsa isa = raster::bestRasterIsa()) {
  tbb::task_arena arena(kThreads);
  const FrameCamera camera = makeFrameCamera(*scene.camera, kWidth, kHeight);
  RasterSettings settings;
  settings.isa = isa;
  GBuffer gbuffer;
  GBufferPass pass;  // keeps its bin arena from frame to frame
  GBufferPassStats last;
  FrameGeometry geometry;  // the vertex stage's arrays, reused under Reuse::Both
  arena.execute([&] {  // warm-up: the G-buffer and the bins exist before the first timed frame
    if (!buildFrameGeometry(scene, camera, geometry)) std::abort();
    pass.render(geometry, camera, settings, gbuffer);
  });
  double vertex_ms = 0, alloc_ms = 0, bin_ms = 0, raster_ms = 0, single = 0, cpu_ms = 0;
  double walk_ms = 0, resolve_ms = 0, bin_cpu_ms = 0;
  for (auto _ : state) {
    if (reuse == Reuse::FreshGBuffer) gbuffer = GBuffer{};  // first touched again
    arena.execute([&] {
      const auto t0 = std::chrono::steady_clock::now();
      if (reuse != Reuse::Both) geometry = FrameGeometry{};
      if (!buildFrameGeometry(scene, camera, geometry)) std::abort();
      vertex_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                       .count();
      last = reuse == Reuse::FreshBins ? renderGBuffer(geometry, camera, settings, gbuffer)
                                       : pass.render(geometry, camera, settings, gbuffer);
    });
    alloc_ms += last.allocate_ms;
    bin_ms += last.bin_ms;
    bin_cpu_ms += last.bin_cpu_ms;
    raster_ms += last.raster_ms;
    single += last.singleThreadFraction(kThreads);
    cpu_ms += last.cpu_ms;
    walk_ms += last.walk_cpu_ms;
    resolve_ms += last.resolve_cpu_ms;
  }
  const double n = double(state.iterations());
  state.counters["triangles/s"] = benchmark::Counter(double(last.bins.triangles_in),
                                                     benchmark::Counter::kIsIterationInvariantRate);
  state.counters["pixels/s"] = benchmark::Counter(double(kWidth) * kHeight,
                                                  benchmark::Counter::kIsIterationInvariantRate);
  state.counters["fragments/s"] = benchmark::Counter(double(last.fragments),
                                                     benchmark::Counter::kIsIterationInvariantRate);
  state.counters["vertex_ms"] = vertex_ms / n;
  state.counters["alloc_ms"] = alloc_ms / n;
  state.counters["bin_ms"] = bin_ms / n;
  state.counters["bin_cpu_ms"] = bin_cpu_ms / n;
  state.counters["raster_ms"] = raster_ms / n;
  state.counters["single_thread"] = single / n;
  state.counters["cpu_ms"] = cpu_ms / n;
  state.counters["walk_cpu_ms"] = walk_ms / n;
  state.counters["resolve_cpu_ms"] = resolve_ms / n;
  state.SetLabel(std::string(raster::rasterIsaName(isa)));
}

void BM_GBuffer_TinyTriangles1M(benchmark::State& state) {
  static const Scene scene = tinyTriangles();
  runGBuffer(state, scene, Reuse::Both);
}
void BM_GBuffer_SphereField240k(benchmark::State& state) {
  static const Scene scene = sphereField(20, 25);  // 400 spheres x 25 x 12 x 2 = 240,000 triangles
  runGBuffer(state, scene, Reuse::Both);
}
void BM_GBuffer_SphereField240kFreshGBuffer(benchmark::State& state) {
  static const Scene scene = sphereField(20, 25);
  runGBuffer(state, scene, Reuse::FreshGBuffer);
}
void BM_GBuffer_SphereField240kFreshBins(benchmark::State& state) {
  static const Scene scene = sphereField(20, 25);
  runGBuffer(state, scene, Reuse::FreshBins);
}
void BM_GBuffer_SphereField240kReference(benchmark::State& state) {
  static const Scene scene = sphereField(20, 25);
  runGBuffer(state, scene, Reuse::Both, raster::RasterIsa::Reference);
}
void BM_GBuffer_SphereField1254k(benchmark::State& state) {
  static const Scene scene = sphereField(20, 56);  // 400 x 56 x 28 x 2 = 1,254,400 triangles
  runGBuffer(state, scene, Reuse::Both);
}
void BM_GBuffer_LightingField258k(benchmark::State& state) {
  static const Scene scene = bench::fieldScene();
  runGBuffer(state, scene, Reuse::Both);
}
void BM_GBuffer_LargeOverdraw1k(benchmark::State& state) {
  static const Scene scene = largeOverdraw();
  runGBuffer(state, scene, Reuse::Both);
}

BENCHMARK(BM_GBuffer_TinyTriangles1M)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_SphereField240k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_SphereField240kFreshGBuffer)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_SphereField240kFreshBins)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_SphereField240kReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_SphereField1254k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_LightingField258k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_LargeOverdraw1k)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tessera

BENCHMARK_MAIN();
