// Stage timings of one frame on two threads (a oneTBB arena pins the
// worker count): the default scene at 1920x1080, and a generated field of
// spheres of about 250k triangles.
//
//   build/bench/tessera_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <cstdio>
#include <cstdlib>

#include <benchmark/benchmark.h>
#include <glm/gtc/matrix_transform.hpp>
#include <tbb/task_arena.h>

#include "core/frame_camera.h"
#include "core/gltf_loader.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "lighting/light_terms.h"
#include "lighting/lighting_pass.h"

namespace tessera {
namespace {

constexpr int kThreads = 2;  // performance is measured on two cores

Scene loadRoom() {
  Expected<LoadedScene> loaded = loadGltf(TESSERA_SOURCE_DIR "/assets/default/room.gltf");
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
    std::exit(1);
  }
  return std::move(loaded->scene);
}

// A grid of UV spheres over a ground plane, lit by a few point lights.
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
  for (int k = 0; k < 8; ++k) {
    Light l;
    l.type = LightType::Point;
    l.position = Vec3(float(k % 4) * 4.0f - 6.0f, 2.0f, -float(k / 4) * 8.0f - 3.0f);
    l.attenuation = Vec3(1.0f, 0.09f, 0.032f);
    s.lights.push_back(l);
  }
  Camera c;
  c.yfov = 0.9f;
  c.znear = 0.1f;
  c.camera_to_world = glm::inverse(glm::lookAt(Vec3(0, 6, 6), Vec3(0, 0, -8), Vec3(0, 1, 0)));
  s.camera = c;
  return s;
}

void runGBuffer(benchmark::State& state, const Scene& scene) {
  tbb::task_arena arena(kThreads);
  const FrameCamera camera = makeFrameCamera(*scene.camera, 1920, 1080);
  GBuffer gbuffer;
  size_t triangles = 0;
  for (auto _ : state) {
    arena.execute([&] {
      Expected<FrameGeometry> geometry = buildFrameGeometry(scene, camera);
      const GBufferPassStats s = renderGBuffer(*geometry, camera, RasterSettings{}, gbuffer);
      triangles = s.bins.triangles_in;
    });
  }
  state.counters["triangles/s"] =
      benchmark::Counter(double(triangles), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["pixels/s"] =
      benchmark::Counter(1920.0 * 1080.0, benchmark::Counter::kIsIterationInvariantRate);
}

void runLighting(benchmark::State& state, const Scene& scene) {
  tbb::task_arena arena(kThreads);
  const FrameCamera camera = makeFrameCamera(*scene.camera, 1920, 1080);
  GBuffer gbuffer;
  arena.execute([&] {
    Expected<FrameGeometry> geometry = buildFrameGeometry(scene, camera);
    renderGBuffer(*geometry, camera, RasterSettings{}, gbuffer);
  });
  const LightSet lights = prepareLights(scene.lights, scene.ambient, AmbientMode::Seed);
  RgbaImage image;
  for (auto _ : state) {
    arena.execute([&] { shadeGBuffer(gbuffer, camera, lights, ShadingSettings{}, LightingOptions{}, image); });
  }
  size_t covered = 0;
  for (uint32_t v : gbuffer.visibility) covered += isCovered(v);
  state.counters["light-pixel evals/s"] = benchmark::Counter(
      double(covered) * double(lights.lights.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_GBuffer_DefaultRoom(benchmark::State& state) { runGBuffer(state, loadRoom()); }
void BM_Lighting_DefaultRoom(benchmark::State& state) { runLighting(state, loadRoom()); }
void BM_GBuffer_SphereField250k(benchmark::State& state) {
  runGBuffer(state, sphereField(20, 56));  // 400 spheres x 56 x 28 x 2 = 250,880 triangles
}
void BM_Lighting_SphereField250k(benchmark::State& state) {
  runLighting(state, sphereField(20, 56));
}

BENCHMARK(BM_GBuffer_DefaultRoom)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Lighting_DefaultRoom)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GBuffer_SphereField250k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Lighting_SphereField250k)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tessera

BENCHMARK_MAIN();
