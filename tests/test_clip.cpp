// Homogeneous clipping (gbuffer/clip.h) and what the pipeline draws from
// triangles that need it: huge, crossing the eye plane, behind the eye, NaN.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <tessera/camera.h>
#include <tessera/frame_camera.h>
#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/renderer.h>
#include <tessera/scene.h>
#include "gbuffer/clip.h"
#include <tessera/gbuffer.h>
#include "gbuffer/limits.h"
#include "gbuffer/raster_tile.h"
#include "gbuffer/setup.h"

namespace tessera {
namespace {

using raster::ClipPlanes;
using raster::kMaxClippedVertices;

constexpr int kW = 64, kH = 48;
constexpr float kYfov = 1.0471975512f;  // 60 degrees
constexpr float kZnear = 0.1f;

Camera MakeCamera(const Mat4& camera_to_world = Mat4(1.0f)) {
  Camera cam;
  cam.yfov = kYfov;
  cam.znear = kZnear;
  cam.zfar = kInfinity;
  cam.camera_to_world = camera_to_world;
  return cam;
}

Vec4 ToClip(const FrameCamera& fc, const Vec3& p) { return fc.world_to_clip * Vec4(p, 1.0f); }

// Barycentrics (1 - a - b, a, b) of p in the plane of t, by least squares in
// 4D, and the distance from p to that plane.
double PlaneResidual(const Vec4 t[3], const Vec4& q, double& a, double& b) {
  const glm::dvec4 v0(t[0]), e1 = glm::dvec4(t[1]) - v0, e2 = glm::dvec4(t[2]) - v0;
  const glm::dvec4 r = glm::dvec4(q) - v0;
  const double m11 = glm::dot(e1, e1), m12 = glm::dot(e1, e2), m22 = glm::dot(e2, e2);
  const double r1 = glm::dot(e1, r), r2 = glm::dot(e2, r);
  const double det = m11 * m22 - m12 * m12;
  a = (r1 * m22 - r2 * m12) / det;
  b = (m11 * r2 - m12 * r1) / det;
  return glm::length(r - a * e1 - b * e2);
}

TEST(Clip, TriangleInsideIsReturnedUnchanged) {
  const ClipPlanes planes = ClipPlanes::forImage(kW, kH);
  const FrameCamera fc = makeFrameCamera(MakeCamera(), kW, kH);
  const Vec4 tri[3] = {ToClip(fc, Vec3(-1, -1, -5)), ToClip(fc, Vec3(1, -1, -5)),
                       ToClip(fc, Vec3(0, 1, -3))};
  for (const Vec4& v : tri) EXPECT_EQ(raster::outcode(planes, v), 0u);
  Vec4 out[kMaxClippedVertices];
  ASSERT_EQ(raster::clipTriangle(planes, tri, out), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], tri[i]) << i;

  // Vertices exactly on the near (z = w), far (z = 0) and guard-band planes
  // are inside.
  const float gx = 2.0f * raster::kGuardBandPixels / kW;
  const Vec4 on_planes[3] = {Vec4(0.0f, 0.0f, 2.0f, 2.0f), Vec4(0.5f, 0.25f, 0.0f, 1.0f),
                             Vec4(gx, 0.0f, 0.5f, 1.0f)};
  for (const Vec4& v : on_planes) EXPECT_EQ(raster::outcode(planes, v), 0u);
  ASSERT_EQ(raster::clipTriangle(planes, on_planes, out), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], on_planes[i]) << i;
}

// The clip volume from its definition (core/frame_camera.h, gbuffer/clip.h):
// 0 <= z <= w, |x| <= gx w, |y| <= gy w with the guard band 2^14 pixels
// from the image centre.
double SpecPlaneDistance(int plane, const Vec4& v) {
  const double gx = 2.0 * raster::kGuardBandPixels / kW, gy = 2.0 * raster::kGuardBandPixels / kH;
  const double x = v.x, y = v.y, z = v.z, w = v.w;
  switch (plane) {
    case 0:
      return w - z;
    case 1:
      return z;
    case 2:
      return x + gx * w;
    case 3:
      return gx * w - x;
    case 4:
      return y + gy * w;
    default:
      return gy * w - y;
  }
}

// Every vertex inside every plane (within eps), on the triangle's plane and
// inside the triangle.
void ExpectValidClip(const ClipPlanes& planes, const Vec4 tri[3], const Vec4* out, int n,
                     const std::string& what) {
  double scale = 0.0;
  for (int i = 0; i < 3; ++i) scale = std::max(scale, double(glm::length(tri[i])));
  for (int i = 0; i < n; ++i) {
    for (int p = 0; p < 6; ++p) {
      const double d = glm::dot(glm::dvec4(planes.planes[p]), glm::dvec4(out[i]));
      EXPECT_GE(d, -1e-5 * scale) << what << ": vertex " << i << " plane " << p;
      EXPECT_GE(SpecPlaneDistance(p, out[i]), -1e-5 * scale)
          << what << ": vertex " << i << " outside spec plane " << p;
    }
    double a, b;
    const double residual = PlaneResidual(tri, out[i], a, b);
    EXPECT_LE(residual, 1e-5 * scale) << what << ": vertex " << i << " off the plane";
    EXPECT_GE(a, -1e-5) << what;
    EXPECT_GE(b, -1e-5) << what;
    EXPECT_LE(a + b, 1.0 + 1e-5) << what;
  }
}

TEST(Clip, NearPlaneCrossingStaysInsidePlanesAndTrianglePlane) {
  const ClipPlanes planes = ClipPlanes::forImage(kW, kH);
  const FrameCamera fc = makeFrameCamera(MakeCamera(), kW, kH);
  // One vertex behind the eye, two in front.
  const Vec4 tri[3] = {ToClip(fc, Vec3(-1, -0.5f, -4)), ToClip(fc, Vec3(1, -0.5f, -4)),
                       ToClip(fc, Vec3(0.2f, -0.5f, 2))};
  EXPECT_NE(raster::outcode(planes, tri[2]) & 1u, 0u);  // outside the near plane
  Vec4 out[kMaxClippedVertices];
  const int n = raster::clipTriangle(planes, tri, out);
  ASSERT_GE(n, 4);  // a quad, possibly cut by the guard band too
  ASSERT_LE(n, kMaxClippedVertices);
  ExpectValidClip(planes, tri, out, n, "near crossing");
  // Two vertices land on the near plane (z = w).
  int on_near = 0;
  for (int i = 0; i < n; ++i) {
    if (std::abs(out[i].w - out[i].z) <= 1e-5f * std::abs(out[i].w)) ++on_near;
    EXPECT_GT(out[i].w, 0.0f);
  }
  EXPECT_GE(on_near, 2);

  // Random triangles around the eye, many crossing several planes, with an
  // infinite and a finite far plane.
  Camera finite = MakeCamera();
  finite.zfar = 15.0f;
  const FrameCamera fc_finite = makeFrameCamera(finite, kW, kH);
  std::mt19937 rng(5u);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int far_clipped = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const float reach = trial % 3 == 0 ? 1e5f : 20.0f;
    const FrameCamera& cam = trial % 2 == 0 ? fc : fc_finite;
    Vec4 t[3];
    for (Vec4& v : t) v = ToClip(cam, reach * Vec3(u(rng), u(rng), u(rng)));
    for (const Vec4& v : t) far_clipped += v.z < 0.0f;
    const int m = raster::clipTriangle(planes, t, out);
    ASSERT_LE(m, kMaxClippedVertices);
    ExpectValidClip(planes, t, out, m, "random " + std::to_string(trial));
    if (HasFailure()) break;
  }
  EXPECT_GT(far_clipped, 100);
}

TEST(Clip, TriangleBehindEyeProducesNothing) {
  const ClipPlanes planes = ClipPlanes::forImage(kW, kH);
  const FrameCamera fc = makeFrameCamera(MakeCamera(), kW, kH);
  const Vec4 tri[3] = {ToClip(fc, Vec3(-1, -1, 3)), ToClip(fc, Vec3(1, -1, 3)),
                       ToClip(fc, Vec3(0, 1, 5))};
  for (const Vec4& v : tri) EXPECT_LT(v.w, 0.0f);
  const unsigned common = raster::outcode(planes, tri[0]) & raster::outcode(planes, tri[1]) &
                          raster::outcode(planes, tri[2]);
  Vec4 out[kMaxClippedVertices];
  const int n = raster::clipTriangle(planes, tri, out);
  EXPECT_TRUE(common != 0 || n == 0) << "common outcode " << common << ", " << n << " vertices";
  EXPECT_EQ(n, 0);

  // Through the pipeline, nothing is drawn.
  Scene scene;
  scene.camera = MakeCamera();
  Material m = phongMaterial(Vec3(0.8f), Vec3(0.0f), 1.0f);
  m.double_sided = true;
  scene.materials.push_back(m);
  Mesh mesh;
  mesh.positions = {Vec3(-1, -1, 3), Vec3(1, -1, 3), Vec3(0, 1, 5)};
  mesh.normals.assign(3, Vec3(0, 0, 1));
  mesh.indices = {0, 1, 2};
  scene.meshes.push_back(mesh);
  scene.instances.push_back(MeshInstance{});
  RenderSettings settings;
  settings.width = kW;
  settings.height = kH;
  settings.threads = 2;
  Expected<Frame> frame = render(scene, settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_EQ(frame->stats.triangles_drawn, 0u);
  for (uint32_t v : frame->gbuffer.visibility) EXPECT_FALSE(isCovered(v));
}

// ---------------------------------------------------------------------------
// Through tessera::render.

Scene OneMeshScene(const Camera& cam, std::vector<Vec3> positions, std::vector<uint32_t> indices,
                   bool double_sided = true) {
  Scene scene;
  scene.camera = cam;
  Material m = phongMaterial(Vec3(0.8f), Vec3(0.1f), 8.0f);
  m.double_sided = double_sided;
  scene.materials.push_back(m);
  scene.ambient = Vec3(0.1f);
  Mesh mesh;
  mesh.positions = std::move(positions);
  mesh.normals.assign(mesh.positions.size(), Vec3(0, 1, 0));
  mesh.indices = std::move(indices);
  scene.meshes.push_back(mesh);
  scene.instances.push_back(MeshInstance{});
  return scene;
}

Expected<Frame> RenderScene(const Scene& scene, int w = kW, int h = kH) {
  RenderSettings settings;
  settings.width = w;
  settings.height = h;
  settings.threads = 2;
  settings.tile_size = 16;
  return render(scene, settings);
}

TEST(Clip, HugeTriangleCoversItsQuadrant) {
  // Right angle at the view axis, legs 1e6 long along +x and +y at z = -5:
  // it covers the top-right quadrant of the image.
  const float big = 1e6f;
  const Scene scene =
      OneMeshScene(MakeCamera(), {Vec3(0, 0, -5), Vec3(big, 0, -5), Vec3(0, big, -5)}, {0, 1, 2});
  Expected<Frame> frame = RenderScene(scene);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  const GBuffer& gb = frame->gbuffer;
  EXPECT_EQ(frame->stats.triangles_drawn, 1u);
  EXPECT_EQ(frame->stats.triangles_clipped, 1u);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      // Centres at x + 0.5: right half is x >= kW / 2, top half y < kH / 2.
      const bool expected = x >= kW / 2 && y < kH / 2;
      const size_t i = gb.index(x, y);
      EXPECT_EQ(isCovered(gb.visibility[i]), expected) << x << "," << y;
      if (expected) {
        EXPECT_NEAR(gb.view_depth[i], 5.0f, 5e-4f) << x << "," << y;
        EXPECT_NEAR(gb.position.z[i], -5.0f, 5e-4f) << x << "," << y;
      }
    }
  }
}

// Screen row of the far edge of a floor: where (0, floor_y, -far) projects.
double ProjectedRow(const FrameCamera& fc, const Vec3& p) {
  const glm::dvec4 c = glm::dmat4(fc.world_to_clip) * glm::dvec4(DVec3(p), 1.0);
  return (1.0 - c.y / c.w) * 0.5 * fc.height;
}

TEST(Clip, FloorCrossingEyePlaneCoversBelowHorizonOnly) {
  // A floor 1 below the eye, from 1e6 behind the camera to `far` in front,
  // seen by a camera pitched down: every row whose centre is below the far
  // edge is fully covered, every row above it is empty.
  for (float far : {1e6f, 50.0f}) {
    for (float pitch : {0.0f, 0.2f, -0.1f}) {
      const Mat4 cam_to_world = glm::rotate(Mat4(1.0f), -pitch, Vec3(1, 0, 0));
      const Camera cam = MakeCamera(cam_to_world);
      const float big = 1e6f, h = -1.0f;
      // Counter-clockwise seen from above (+y): the front face looks up.
      const Scene scene = OneMeshScene(
          cam, {Vec3(-big, h, big), Vec3(big, h, big), Vec3(big, h, -far), Vec3(-big, h, -far)},
          {0, 1, 2, 0, 2, 3}, /*double_sided=*/false);
      Expected<Frame> frame = RenderScene(scene);
      ASSERT_TRUE(frame.ok()) << frame.error().message;
      const GBuffer& gb = frame->gbuffer;
      const double horizon = ProjectedRow(frame->camera, Vec3(0.0f, h, -far));
      const std::string what = "far " + std::to_string(far) + " pitch " + std::to_string(pitch) +
                               " horizon row " + std::to_string(horizon);
      EXPECT_EQ(frame->stats.triangles_culled, 0u) << what;
      // Both halves need the clipper unless one is trivially outside (for a
      // short floor, the half beyond the diagonal lies far to the right).
      EXPECT_GE(frame->stats.triangles_clipped, 1u) << what;
      EXPECT_GE(frame->stats.triangles_drawn, 1u) << what;
      int covered_rows = 0;
      for (int y = 0; y < kH; ++y) {
        const double centre = y + 0.5;
        if (std::abs(centre - horizon) < 0.05) continue;  // too close to call
        const bool expected = centre > horizon;
        covered_rows += expected;
        for (int x = 0; x < kW; ++x) {
          const size_t i = gb.index(x, y);
          ASSERT_EQ(isCovered(gb.visibility[i]), expected) << what << " pixel " << x << "," << y;
          if (expected) {
            EXPECT_NEAR(gb.position.y[i], h, 1e-3f) << what << " pixel " << x << "," << y;
            EXPECT_GT(gb.view_depth[i], 0.0f) << what;
            EXPECT_NEAR(gb.normal.y[i], 1.0f, 1e-5f) << what;
            // Reversed-Z depth ~ znear / view depth. Float clip coordinates
            // of vertices 1e6 away carry absolute errors ~0.06, which tilt
            // the depth plane by up to ~1% here: a loose bound.
            EXPECT_NEAR(gb.depth[i], kZnear / gb.view_depth[i], 2e-2f * kZnear / gb.view_depth[i])
                << what << " pixel " << x << "," << y;
          }
        }
      }
      EXPECT_GT(covered_rows, 0) << what;
      EXPECT_LT(covered_rows, kH) << what;
    }
  }
}

// Screen row where the floor y = h meets view depth d straight ahead, for a
// camera at the origin pitched down by `pitch` (rotation -pitch about x).
double FloorRowAtViewDepth(double h, double pitch, double d) {
  // View (0, yv, -d) is world (0, yv cos(phi) + d sin(phi), ...), phi = -pitch.
  const double phi = -pitch;
  const double yv = (h - d * std::sin(phi)) / std::cos(phi);
  const double f = 1.0 / std::tan(double(kYfov) / 2.0);
  return (1.0 - f * yv / d) * 0.5 * kH;
}

TEST(Clip, FloorNearPlaneCutHasNoStrayRows) {
  // A floor just below the eye (h = -0.05, znear = 0.1), so the near plane
  // cuts it on screen: rows whose centre lies between the far edge and the
  // near-plane line are covered, all others empty.
  for (float big : {1e3f, 1e6f}) {
    for (float pitch : {0.0f, 0.2f, 0.3f}) {
      const Mat4 cam_to_world = glm::rotate(Mat4(1.0f), -pitch, Vec3(1, 0, 0));
      const float h = -0.05f;
      const Scene scene = OneMeshScene(
          MakeCamera(cam_to_world),
          {Vec3(-big, h, big), Vec3(big, h, big), Vec3(big, h, -big), Vec3(-big, h, -big)},
          {0, 1, 2, 0, 2, 3}, /*double_sided=*/false);
      Expected<Frame> frame = RenderScene(scene);
      ASSERT_TRUE(frame.ok()) << frame.error().message;
      const GBuffer& gb = frame->gbuffer;
      const double far_row = ProjectedRow(frame->camera, Vec3(0.0f, h, -big));
      const double near_row = FloorRowAtViewDepth(h, pitch, kZnear);
      const std::string what = "floor " + std::to_string(big) + " pitch " + std::to_string(pitch) +
                               " rows (" + std::to_string(far_row) + ", " +
                               std::to_string(near_row) + ")";
      int covered_rows = 0;
      for (int y = 0; y < kH; ++y) {
        const double centre = y + 0.5;
        if (std::abs(centre - far_row) < 0.05 || std::abs(centre - near_row) < 0.05) continue;
        const bool expected = centre > far_row && centre < near_row;
        covered_rows += expected;
        int covered = 0;
        for (int x = 0; x < kW; ++x) covered += isCovered(gb.visibility[gb.index(x, y)]);
        EXPECT_EQ(covered, expected ? kW : 0) << what << ": row " << y;
      }
      EXPECT_GT(covered_rows, 0) << what;
    }
  }
}

TEST(Clip, FarPlaneCutsFloorAtZfar) {
  // A floor 1 below the eye seen by a camera with zfar = 20: rows whose
  // centre is below the floor's far-plane line are covered, rows above not.
  for (float pitch : {0.0f, 0.15f}) {
    const Mat4 cam_to_world = glm::rotate(Mat4(1.0f), -pitch, Vec3(1, 0, 0));
    Camera cam = MakeCamera(cam_to_world);
    cam.zfar = 20.0f;
    const float big = 1000.0f, h = -1.0f;
    const Scene scene = OneMeshScene(
        cam, {Vec3(-big, h, big), Vec3(big, h, big), Vec3(big, h, -big), Vec3(-big, h, -big)},
        {0, 1, 2, 0, 2, 3}, /*double_sided=*/false);
    Expected<Frame> frame = RenderScene(scene);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    const GBuffer& gb = frame->gbuffer;
    // The floor point straight ahead at view depth 20: view (0, yv, -20)
    // with the world height h.
    const double phi = -double(pitch);
    const double yv = (double(h) - 20.0 * std::sin(phi)) / std::cos(phi);
    const double f = 1.0 / std::tan(double(kYfov) / 2.0);
    const double line = (1.0 - f * yv / 20.0) * 0.5 * kH;
    const std::string what =
        "pitch " + std::to_string(pitch) + " far line row " + std::to_string(line);
    int covered_rows = 0;
    for (int y = 0; y < kH; ++y) {
      const double centre = y + 0.5;
      if (std::abs(centre - line) < 0.1) continue;
      const bool expected = centre > line;
      covered_rows += expected;
      for (int x = 0; x < kW; ++x) {
        const size_t i = gb.index(x, y);
        ASSERT_EQ(isCovered(gb.visibility[i]), expected) << what << " pixel " << x << "," << y;
        if (expected) {
          EXPECT_LE(gb.view_depth[i], 20.0f * 1.001f) << what;
          EXPECT_GE(gb.depth[i], -1e-6f) << what;
        }
      }
    }
    EXPECT_GT(covered_rows, 0) << what;
    EXPECT_LT(covered_rows, kH) << what;
  }
}

// Clips, fans, sets up and rasterizes one triangle as binning does, each
// piece into the same fresh G-buffer; returns the covered mask.
std::vector<uint8_t> RasterThroughClipper(const FrameCamera& fc, const Vec3 p[3]) {
  const ClipPlanes planes = ClipPlanes::forImage(fc.width, fc.height);
  GBuffer gb;
  gb.allocate(fc.width, fc.height, false);
  Vec4 tri[3];
  unsigned all = ~0u, any = 0u;
  for (int i = 0; i < 3; ++i) {
    tri[i] = fc.world_to_clip * Vec4(p[i], 1.0f);
    const unsigned c = raster::outcode(planes, tri[i]);
    all &= c;
    any |= c;
  }
  std::vector<uint8_t> mask(gb.pixelCount(), 0);
  if (all != 0) return mask;
  Vec4 poly[kMaxClippedVertices];
  int n = 3;
  if (any != 0) {
    n = raster::clipTriangle(planes, tri, poly);
  } else {
    std::copy(tri, tri + 3, poly);
  }
  for (int k = 1; k + 1 < n; ++k) {
    const Vec4 fan[3] = {poly[0], poly[k], poly[k + 1]};
    raster::TriangleSetup s;
    if (raster::setupTriangle(fan, fc.width, fc.height, false, 0, s) != raster::SetupResult::Ok)
      continue;
    raster::rasterTriangle(s, raster::TileRect{0, 0, fc.width, fc.height}, gb);
  }
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = isCovered(gb.visibility[i]);
  return mask;
}

TEST(Clip, QuadCrossingNearPlaneCoversEachPixelOnce) {
  // Random planar quads through the near plane, the near plane's line and
  // the shared diagonal on screen: every pixel whose ray meets the quad
  // beyond znear is covered by exactly one of its two triangles, others by
  // none. Samples within 0.05 pixel of a boundary are not judged.
  const FrameCamera fc = makeFrameCamera(MakeCamera(), kW, kH);
  const double tan_half = std::tan(double(kYfov) / 2.0);
  std::mt19937 rng(31u);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int judged_inside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 c(0.1f * u(rng), 0.1f * u(rng), -0.1f + 0.05f * u(rng));
    const Vec3 a = Vec3(u(rng), u(rng), 0.3f * u(rng)) * 0.2f;
    const Vec3 b = Vec3(u(rng), u(rng), u(rng)) * 0.3f;
    const Vec3 q[4] = {c - a - b, c + a - b, c + a + b, c - a + b};
    const Vec3 t0[3] = {q[0], q[1], q[2]}, t1[3] = {q[0], q[2], q[3]};
    const std::vector<uint8_t> m0 = RasterThroughClipper(fc, t0);
    const std::vector<uint8_t> m1 = RasterThroughClipper(fc, t1);
    // Inside test of the ray through screen point (sx, sy): quad parameters
    // (s, t) in [-1, 1] and a hit beyond the near plane.
    const DVec3 dc(c), da(a), db(b);
    const DVec3 normal = glm::cross(da, db);
    auto inside = [&](double sx, double sy) {
      const DVec3 d((2.0 * sx / kW - 1.0) * tan_half * kW / kH, (1.0 - 2.0 * sy / kH) * tan_half,
                    -1.0);
      const double denom = glm::dot(normal, d);
      if (denom == 0.0) return false;
      const double lambda = glm::dot(normal, dc) / denom;  // view depth of the hit
      if (!(lambda >= double(kZnear))) return false;
      const DVec3 r = lambda * d - dc;
      // Solve r = s a + t b in the plane.
      const double aa = glm::dot(da, da), ab = glm::dot(da, db), bb = glm::dot(db, db);
      const double ra = glm::dot(r, da), rb = glm::dot(r, db), det = aa * bb - ab * ab;
      const double s = (ra * bb - rb * ab) / det, t = (aa * rb - ab * ra) / det;
      return std::abs(s) <= 1.0 && std::abs(t) <= 1.0;
    };
    int failures = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const size_t i = size_t(y) * kW + x;
        const int count = m0[i] + m1[i];
        if (count > 1 && failures++ < 4) {
          ADD_FAILURE() << "trial " << trial << ": pixel " << x << "," << y << " covered twice";
        }
        const double sx = x + 0.5, sy = y + 0.5, e = 0.05;
        const bool in = inside(sx, sy);
        if (in != inside(sx - e, sy) || in != inside(sx + e, sy) || in != inside(sx, sy - e) ||
            in != inside(sx, sy + e)) {
          continue;  // too close to a boundary to call
        }
        judged_inside += in;
        if (count != int(in) && count <= 1 && failures++ < 4) {
          ADD_FAILURE() << "trial " << trial << ": pixel " << x << "," << y << " covered " << count
                        << " times, expected " << in;
        }
      }
    }
  }
  EXPECT_GT(judged_inside, 10000);
}

TEST(Clip, ImageOutcodeEqualsThePlaneLoop) {
  for (const auto& [w, h] : {std::pair{64, 48}, std::pair{1920, 1080}, std::pair{7, 16384}}) {
    const ClipPlanes planes = ClipPlanes::forImage(w, h);
    const float gx = planes.planes[2].w, gy = planes.planes[4].w;
    std::mt19937 rng(uint32_t(w + h));
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    for (int i = 0; i < 100000; ++i) {
      const float wc = u(rng);
      Vec4 v(u(rng) * gx, u(rng) * gy, u(rng), wc);
      switch (i % 5) {  // exactly on planes
        case 0: v.x = -gx * wc; break;
        case 1: v.z = wc; break;
        case 2: v.z = 0.0f; break;
        case 3: v.y = gy * wc; break;
        default: break;
      }
      ASSERT_EQ(raster::imageOutcode(gx, gy, v), raster::outcode(planes, v))
          << v.x << " " << v.y << " " << v.z << " " << v.w;
    }
  }
}

TEST(Clip, NonFiniteVerticesAreCountedInvalid) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Scene scene =
      OneMeshScene(MakeCamera(),
                   {Vec3(-1, -1, -4), Vec3(1, -1, -4), Vec3(0, 1, -4),  // valid
                    Vec3(nan, 0, -4), Vec3(1, 0, -4), Vec3(0, 1, -4), Vec3(0, 0, -4),
                    Vec3(inf, 0, -4), Vec3(0, 1, -4), Vec3(0, 0, -4), Vec3(1, 0, -4),
                    Vec3(0, -inf, -4), Vec3(0, 0, inf), Vec3(1, 0, -4), Vec3(0, 1, -4)},
                   {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14});
  Expected<Frame> frame = RenderScene(scene);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_EQ(frame->stats.triangles_in, 5u);
  EXPECT_EQ(frame->stats.triangles_invalid, 4u);
  EXPECT_EQ(frame->stats.triangles_drawn, 1u);
  const GBuffer& gb = frame->gbuffer;
  EXPECT_TRUE(isCovered(gb.visibility[gb.index(kW / 2, kH / 2)]));
  for (size_t i = 0; i < gb.pixelCount(); ++i) {
    if (!isCovered(gb.visibility[i])) continue;
    EXPECT_EQ(primitiveOf(gb.visibility[i]), 0u);
    EXPECT_TRUE(std::isfinite(gb.view_depth[i]));
  }
}

// Found by fuzzing: a vertex the clipper keeps can still project to NaN or
// a runaway coordinate when w rounds to 0; setup drops the triangle instead
// of converting NaN to an integer (undefined behaviour).
TEST(Clip, SetupDropsTrianglesWhoseProjectionIsNotFinite) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Vec4 good[3] = {Vec4(-0.5f, -0.5f, 0.5f, 1.0f), Vec4(0.5f, -0.5f, 0.5f, 1.0f),
                        Vec4(0.0f, 0.5f, 0.5f, 1.0f)};
  raster::TriangleSetup s;
  ASSERT_EQ(raster::setupTriangle(good, 64, 48, false, 0, s), raster::SetupResult::Ok);
  for (const Vec4& bad : {Vec4(0.0f, 0.0f, 0.0f, 0.0f), Vec4(1.0f, 0.0f, 0.0f, 1e-30f),
                          Vec4(nan, 0.0f, 0.5f, 1.0f), Vec4(0.0f, 0.0f, 0.5f, -1.0f)}) {
    for (int k = 0; k < 3; ++k) {
      Vec4 tri[3] = {good[0], good[1], good[2]};
      tri[k] = bad;
      EXPECT_EQ(raster::setupTriangle(tri, 64, 48, false, 0, s), raster::SetupResult::Degenerate)
          << "vertex " << k << " = (" << bad.x << ", " << bad.y << ", " << bad.z << ", " << bad.w
          << ")";
    }
  }
}

}  // namespace
}  // namespace tessera
