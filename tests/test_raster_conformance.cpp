// Conformance of the whole G-buffer pass: far-away and degenerate input,
// depth precision in the far half of the range, interpolation against the
// analytic ray-plane intersection, and a final image (lighting included)
// that is bit-identical for every thread count and tile size.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <tessera/camera.h>
#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/renderer.h>
#include <tessera/scene.h>
#include <tessera/gbuffer.h>
#include "random_triangles.h"

namespace tessera {
namespace {

constexpr float kYfov = 1.0471975512f;  // 60 degrees

Scene emptyScene(float znear, float zfar) {
  Scene scene;
  Camera cam;
  cam.yfov = kYfov;
  cam.znear = znear;
  cam.zfar = zfar;
  cam.camera_to_world = Mat4(1.0f);  // at the origin, looking down -Z
  scene.camera = cam;
  scene.materials.push_back(phongMaterial(Vec3(0.8f), Vec3(0.2f), 16.0f));
  scene.meshes.emplace_back();
  scene.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  return scene;
}

void addTriangle(Mesh& m, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
  for (const Vec3& p : {a, b, c}) {
    m.indices.push_back(uint32_t(m.positions.size()));
    m.positions.push_back(p);
    m.normals.push_back(std::isfinite(n.x) ? n : Vec3(0, 0, 1));
  }
}

// Quad facing +Z at depth z (negative) over [x0, x1] x [y0, y1].
void addFacingQuad(Mesh& m, float x0, float y0, float x1, float y1, float z) {
  addTriangle(m, Vec3(x0, y0, z), Vec3(x1, y0, z), Vec3(x1, y1, z));
  addTriangle(m, Vec3(x0, y0, z), Vec3(x1, y1, z), Vec3(x0, y1, z));
}

Frame renderOrDie(const Scene& scene, int w, int h, int threads = 2, int tile = 64) {
  RenderSettings settings;
  settings.width = w;
  settings.height = h;
  settings.threads = threads;
  settings.tile_size = tile;
  Expected<Frame> frame = render(scene, settings);
  EXPECT_TRUE(frame.ok()) << (frame.ok() ? "" : frame.error().message);
  if (!frame.ok()) return Frame{};
  return std::move(frame.value());
}

size_t coveredCount(const GBuffer& gb) {
  size_t n = 0;
  for (uint32_t v : gb.visibility) n += isCovered(v);
  return n;
}

TEST(RasterConformance, VerticesAMillionUnitsAwayCoverTheViewWithoutStrayPixels) {
  // A floor y = -1 reaching 1e6 units in every direction: below the horizon
  // every pixel is covered, above it none (the clipper cuts it at the near
  // plane and the guard band, in double).
  Scene scene = emptyScene(0.1f, kInfinity);
  const float e = 1e6f;
  addTriangle(scene.meshes[0],
              Vec3(-e, -1, e), Vec3(e, -1, e), Vec3(e, -1, -e));
  addTriangle(scene.meshes[0], Vec3(-e, -1, e), Vec3(e, -1, -e), Vec3(-e, -1, -e));
  constexpr int kW = 128, kH = 96;
  const Frame f = renderOrDie(scene, kW, kH);
  ASSERT_EQ(f.gbuffer.width, kW);
  EXPECT_EQ(f.stats.triangles_invalid, 0u);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool covered = isCovered(f.gbuffer.visibility[f.gbuffer.index(x, y)]);
      // The horizon of an infinite floor is the image's middle row boundary;
      // the floor ends 1e6 away, a hair below it (1e-6 rad: far under a pixel).
      if (y >= kH / 2 + 1) {
        EXPECT_TRUE(covered) << x << "," << y;
      }
      if (y < kH / 2) {
        EXPECT_FALSE(covered) << x << "," << y;
      }
    }
  }
}

TEST(RasterConformance, ZeroAreaAndSampleFreeSliversDrawNothing) {
  Scene scene = emptyScene(0.1f, 100.0f);
  Material two_sided = scene.materials[0];
  two_sided.double_sided = true;
  scene.materials[0] = two_sided;
  Mesh& m = scene.meshes[0];
  // Collinear, repeated-vertex and point triangles.
  for (int i = 0; i < 20; ++i) {
    const float t = 0.05f * float(i);
    m.positions.insert(m.positions.end(), {Vec3(-1 + t, -1, -3), Vec3(t, 0, -3), Vec3(1 + t, 1, -3)});
    m.positions.insert(m.positions.end(), {Vec3(t, 0.2f, -3), Vec3(t, 0.2f, -3), Vec3(t + 0.5f, 0, -3)});
    m.positions.insert(m.positions.end(), {Vec3(t, t, -4), Vec3(t, t, -4), Vec3(t, t, -4)});
  }
  // Slivers narrower than a thousandth of a pixel between pixel centres.
  for (int i = 0; i < 20; ++i) {
    const float x = -0.5f + 0.05f * float(i);
    m.positions.insert(m.positions.end(), {Vec3(x, -1, -3), Vec3(x + 1e-6f, 1, -3), Vec3(x, 1, -3)});
  }
  for (size_t i = 0; i < m.positions.size(); ++i) {
    m.normals.push_back(Vec3(0, 0, 1));
    m.indices.push_back(uint32_t(i));
  }
  const Frame f = renderOrDie(scene, 64, 48);
  ASSERT_EQ(f.gbuffer.width, 64);
  EXPECT_EQ(f.stats.triangles_in, 80u);
  EXPECT_EQ(f.stats.triangles_invalid, 0u);
  // A sliver may touch a sample it truly contains; none of these do at 64x48
  // except by the top-left rule on a vertical edge through a centre, which
  // the offsets above avoid.
  EXPECT_EQ(coveredCount(f.gbuffer), 0u);
}

TEST(RasterConformance, SurfacesATenThousandthOfTheDistanceApartResolveInTheFarHalf) {
  // Reversed-Z float32: depth = znear / d for an infinite far plane, whose
  // float spacing is ~6e-8 relative at any distance, so two planes 1e-4 d
  // apart differ by ~1700 ulps. Checked with a finite far plane too, in the
  // far half of [znear, zfar].
  for (float zfar : {kInfinity, 1000.0f}) {
    for (float d : {600.0f, 900.0f}) {
      if (d >= zfar) continue;
      for (int order = 0; order < 2; ++order) {
        Scene scene = emptyScene(0.1f, zfar);
        const float near_z = -d, far_z = -d * (1.0f + 1e-4f);
        const float s = d;  // quads much larger than the view
        if (order == 0) {
          addFacingQuad(scene.meshes[0], -s, -s, s, s, far_z);
          addFacingQuad(scene.meshes[0], -s, -s, s, s, near_z);
        } else {
          addFacingQuad(scene.meshes[0], -s, -s, s, s, near_z);
          addFacingQuad(scene.meshes[0], -s, -s, s, s, far_z);
        }
        const Frame f = renderOrDie(scene, 64, 48);
        ASSERT_EQ(f.gbuffer.width, 64);
        const uint32_t near_first = order == 0 ? 2u : 0u;  // primitives of the near quad
        for (size_t i = 0; i < f.gbuffer.pixelCount(); ++i) {
          const uint32_t vis = f.gbuffer.visibility[i];
          ASSERT_TRUE(isCovered(vis)) << i;
          ASSERT_EQ(primitiveOf(vis) / 2, near_first / 2)
              << "zfar " << zfar << " d " << d << " order " << order << " pixel " << i;
        }
      }
    }
  }
}

TEST(RasterConformance, PositionsMatchTheAnalyticIntersectionWithinTheStatedBound) {
  // Random tilted triangles; at every covered pixel the stored world
  // position is the ray-plane intersection computed here in long double, to
  // within 1e-6 of the view distance (the float G-buffer's rounding is 6e-8;
  // the double barycentrics contribute ~1e-12), and the view depth likewise.
  constexpr int kW = 96, kH = 72;
  std::mt19937 rng(3u);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Scene scene = emptyScene(0.1f, kInfinity);
  Material two_sided = scene.materials[0];
  two_sided.double_sided = true;
  scene.materials[0] = two_sided;
  for (int t = 0; t < 60; ++t) {
    const Vec3 c(3.0f * u(rng), 2.0f * u(rng), -8.0f + 4.0f * u(rng));
    addTriangle(scene.meshes[0], c + 2.0f * Vec3(u(rng), u(rng), u(rng)),
                c + 2.0f * Vec3(u(rng), u(rng), u(rng)), c + 2.0f * Vec3(u(rng), u(rng), u(rng)));
  }
  const Frame f = renderOrDie(scene, kW, kH);
  ASSERT_EQ(f.gbuffer.width, kW);
  const Mesh& m = scene.meshes[0];
  const long double tan_half = std::tan(0.5L * kYfov);
  int checked = 0;
  long double worst = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const size_t i = f.gbuffer.index(x, y);
      const uint32_t vis = f.gbuffer.visibility[i];
      if (!isCovered(vis)) continue;
      const uint32_t prim = primitiveOf(vis);
      const Vec3 p0 = m.positions[3 * prim], p1 = m.positions[3 * prim + 1],
                 p2 = m.positions[3 * prim + 2];
      // The pixel's ray from the origin and the triangle's plane, exactly.
      const long double dx = (2.0L * (x + 0.5L) / kW - 1.0L) * tan_half * kW / kH;
      const long double dy = (1.0L - 2.0L * (y + 0.5L) / kH) * tan_half, dz = -1.0L;
      const long double ax = p1.x - p0.x, ay = p1.y - p0.y, az = p1.z - p0.z;
      const long double bx = p2.x - p0.x, by = p2.y - p0.y, bz = p2.z - p0.z;
      const long double nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
      const long double t = (nx * p0.x + ny * p0.y + nz * p0.z) / (nx * dx + ny * dy + nz * dz);
      const long double ex = t * dx, ey = t * dy, ez = t * dz;
      const long double dist = std::sqrt(ex * ex + ey * ey + ez * ez);
      // Only samples inside the exact triangle by a margin: at its edges the
      // snapped coverage may include samples just outside, whose barycentrics
      // the resolve clamps onto the edge (by design).
      const long double qx = ex - p0.x, qy = ey - p0.y, qz = ez - p0.z;
      const long double nn = nx * nx + ny * ny + nz * nz;
      const long double s1 = ((qy * bz - qz * by) * nx + (qz * bx - qx * bz) * ny +
                              (qx * by - qy * bx) * nz) / nn;
      const long double s2 = ((ay * qz - az * qy) * nx + (az * qx - ax * qz) * ny +
                              (ax * qy - ay * qx) * nz) / nn;
      if (std::min({s1, s2, 1.0L - s1 - s2}) < 1e-3L) continue;
      const Vec3 pos = f.gbuffer.position.get(i);
      const long double err = std::sqrt((pos.x - ex) * (pos.x - ex) + (pos.y - ey) * (pos.y - ey) +
                                        (pos.z - ez) * (pos.z - ez)) / dist;
      worst = std::max(worst, err);
      EXPECT_LE(double(err), 1e-6) << x << "," << y;
      EXPECT_NEAR(double(f.gbuffer.view_depth[i]), double(t), 1e-6 * double(t)) << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  RecordProperty("worst_relative_position_error", std::to_string(double(worst)));
}

Scene litRandomScene(int triangles, uint32_t seed) {
  Scene scene = emptyScene(0.1f, kInfinity);
  addRandomTriangles(scene, triangles, seed);
  Light lamp;
  lamp.type = LightType::Point;
  lamp.position = Vec3(1.0f, 2.0f, -2.0f);
  scene.lights.push_back(lamp);
  scene.ambient = Vec3(0.1f);
  return scene;
}

bool sameImage(const RgbaImage& a, const RgbaImage& b) {
  auto same = [](const Plane<float>& p, const Plane<float>& q) {
    return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * 4) == 0;
  };
  return same(a.r, b.r) && same(a.g, b.g) && same(a.b, b.b) && same(a.a, b.a);
}

TEST(RasterConformance, FinalImageIsBitIdenticalForThreads1248AndEveryTileSize16To128) {
  constexpr int kW = 96, kH = 64;
  const Scene scene = litRandomScene(3000, 21u);
  const Frame ref = renderOrDie(scene, kW, kH, 1, 64);
  const RgbaImage* ref_image = ref.image(ShadingVariant::Phong);
  ASSERT_NE(ref_image, nullptr);
  EXPECT_GT(ref.stats.triangles_drawn, 1500u);
  int compared = 0;
  for (int threads : {1, 2, 4, 8}) {
    for (int tile = 16; tile <= 128; ++tile) {
      const Frame f = renderOrDie(scene, kW, kH, threads, tile);
      const RgbaImage* image = f.image(ShadingVariant::Phong);
      ASSERT_NE(image, nullptr);
      ASSERT_TRUE(sameImage(*ref_image, *image)) << threads << " threads, tile " << tile;
      ASSERT_EQ(std::memcmp(ref.gbuffer.visibility.data(), f.gbuffer.visibility.data(),
                            ref.gbuffer.visibility.size() * 4), 0)
          << threads << " threads, tile " << tile;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 4 * 113);
}

}  // namespace
}  // namespace tessera
