// Per-tile light culling is conservative and deterministic: the image with
// light lists equals the image without them, and the lists do not depend on
// the thread count.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "lighting/cull.h"
#include "lighting/lighting_pass.h"
#include "lighting/tile_bounds.h"
#include "lighting_fixtures.h"
#include "reference/camera_rays.h"
#include "reference/lighting.h"

namespace tessera {
namespace {

RgbaImage lit(const testing::LitScene& ls, const LightSet& lights, CullingMode mode,
              LightingPath path, Plane<float>* count = nullptr, int tile = 16) {
  LightingOptions o;
  o.culling = mode;
  o.path = path;
  o.tile_size = tile;
  RgbaImage img;
  shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, o, img, count);
  return img;
}

void expectIdentical(const RgbaImage& a, const RgbaImage& b) {
  ASSERT_EQ(a.r.size(), b.r.size());
  for (size_t i = 0; i < a.r.size(); ++i) {
    ASSERT_EQ(a.r[i], b.r[i]) << "pixel " << i;
    ASSERT_EQ(a.g[i], b.g[i]) << "pixel " << i;
    ASSERT_EQ(a.b[i], b.b[i]) << "pixel " << i;
  }
}

// Lights left out of a tile contribute exactly zero (they are past their
// influence radius at every pixel of it), so the sums are bit-identical.
TEST(LightCulling, CullingIsConservativeAgainstBruteForce) {
  for (uint32_t seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE(seed);
    const testing::LitScene ls = testing::rasterize(testing::randomLitScene(seed, 300), 160, 96);
    const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::OpenGL);
    const RgbaImage all = lit(ls, lights, CullingMode::None, LightingPath::Reference);
    for (int tile : {8, 16, 32}) {
      SCOPED_TRACE(tile);
      expectIdentical(lit(ls, lights, CullingMode::Tiles, LightingPath::Reference, nullptr, tile),
                      all);
      expectIdentical(
          lit(ls, lights, CullingMode::Clusters, LightingPath::Reference, nullptr, tile), all);
    }
  }
}

TEST(LightCulling, SimdImageIsTheSameWithAndWithoutCulling) {
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(9, 400), 160, 96);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  const RgbaImage all = lit(ls, lights, CullingMode::None, LightingPath::Simd);
  expectIdentical(lit(ls, lights, CullingMode::Tiles, LightingPath::Simd), all);
  expectIdentical(lit(ls, lights, CullingMode::Clusters, LightingPath::Simd), all);
}

TEST(LightCulling, ClustersEvaluateNoMoreLightsThanTilesAndTilesNoMoreThanNone) {
  Scene scene = testing::randomLitScene(3, 500);
  for (Light& l : scene.lights) {  // every local light bounded by a short range
    if (l.type != LightType::Distant) l.range = std::min(l.range, 3.0f);
  }
  const testing::LitScene ls = testing::rasterize(std::move(scene), 160, 96);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  Plane<float> none, tiles, clusters;
  lit(ls, lights, CullingMode::None, LightingPath::Simd, &none);
  lit(ls, lights, CullingMode::Tiles, LightingPath::Simd, &tiles);
  lit(ls, lights, CullingMode::Clusters, LightingPath::Simd, &clusters);
  double sum_none = 0, sum_tiles = 0, sum_clusters = 0;
  for (size_t i = 0; i < none.size(); ++i) {
    ASSERT_LE(clusters[i], tiles[i]);
    ASSERT_LE(tiles[i], none[i]);
    sum_none += none[i];
    sum_tiles += tiles[i];
    sum_clusters += clusters[i];
  }
  // Short-range lights over a wide field: culling must actually cull.
  EXPECT_LT(sum_tiles, 0.3 * sum_none);
  EXPECT_LE(sum_clusters, sum_tiles);
  // Distant lights are in every covered pixel's list.
  for (size_t i = 0; i < none.size(); ++i) {
    if (isCovered(ls.gbuffer.visibility[i])) {
      ASSERT_GE(clusters[i], 2.0f);
    }
  }
}

TEST(LightCulling, LightListsAreIdenticalForAnyThreadCount) {
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(21, 20000), 320, 180);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  const LightingTileGrid grid(320, 180, 16);
  const auto bounds = computeTileDepthBounds(ls.gbuffer, grid);
  std::vector<TileLightLists> results;
  for (int threads : {1, 2, 4, 8}) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      results.push_back(buildTileLightLists(lights, ls.camera, grid, bounds, CullingMode::Clusters));
    });
  }
  for (size_t k = 1; k < results.size(); ++k) {
    EXPECT_EQ(results[k].offsets, results[0].offsets);
    EXPECT_EQ(results[k].lights, results[0].lights);
  }
  // Ascending light order in every list.
  for (int t = 0; t < grid.count(); ++t) {
    const uint32_t* ids = results[0].begin(t);
    for (size_t k = 1; k < results[0].count(t); ++k) ASSERT_LT(ids[k - 1], ids[k]);
  }
}

// The lists by what they are for, computed without the culling code: with
// the influence radius and spot cone of docs/shading-model.md in double
// (tests/reference/lighting.h), a light that reaches a covered pixel of a
// tile must be in that tile's list; and a listed light's sphere must meet
// the tile's frustum between the tile's nearest and farthest surface
// (its four side planes grown by a pixel, the depth range by 1e-4 of
// itself, the radius by 1e-3: the stated float margins, doubled). Clusters
// list a subset of tiles'. Was LightListsAreTheReferencesForEveryInstructionSet,
// whose reference lists came from lightTileRect, the scalar build of the
// kernel under test.
class CullingKernel : public ::testing::TestWithParam<KernelIsa> {};

TEST_P(CullingKernel, ListsHoldEveryLightThatReachesATileAndNoneThatCannot) {
  const KernelIsa isa = GetParam();
  if (!kernelAvailable(isa)) GTEST_SKIP() << isaName(isa) << " is not built or this CPU lacks it";
  constexpr int kW = 320, kH = 180;
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(23, 3000), kW, kH);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  const reference::RefCamera cam = reference::makeCamera(ls.scene, kW, kH, false);
  const reference::LightRig rig =
      reference::makeRig(ls.scene, false, true, cam.forward, cam.up, cam.right);
  ASSERT_EQ(rig.lights.size(), lights.lights.size());
  const GBuffer& gb = ls.gbuffer;
  for (int tile : {4, 16, 32}) {
    const LightingTileGrid grid(kW, kH, tile);
    const auto bounds = computeTileDepthBounds(gb, grid);
    const TileLightLists tiles = buildTileLightLists(lights, ls.camera, grid, bounds, CullingMode::Tiles, isa);
    const TileLightLists clusters =
        buildTileLightLists(lights, ls.camera, grid, bounds, CullingMode::Clusters, isa);
    size_t reached = 0;
    for (int ty = 0; ty < grid.tiles_y; ++ty) {
      for (int tx = 0; tx < grid.tiles_x; ++tx) {
        const int t = ty * grid.tiles_x + tx;
        SCOPED_TRACE(::testing::Message() << isaName(isa) << " tile size " << tile << " tile " << tx << "," << ty);
        const std::vector<uint32_t> listed(tiles.begin(t), tiles.begin(t) + tiles.count(t));
        const std::vector<uint32_t> in_clusters(clusters.begin(t), clusters.begin(t) + clusters.count(t));
        ASSERT_TRUE(std::is_sorted(listed.begin(), listed.end()));
        ASSERT_TRUE(std::includes(listed.begin(), listed.end(), in_clusters.begin(), in_clusters.end()));
        // The tile's pixels: world positions and the view-depth range.
        double z_lo = reference::kInf, z_hi = -reference::kInf;
        std::vector<reference::D3> points;
        for (int y = ty * tile; y < std::min(kH, (ty + 1) * tile); ++y) {
          for (int x = tx * tile; x < std::min(kW, (tx + 1) * tile); ++x) {
            const size_t i = gb.index(x, y);
            if (!isCovered(gb.visibility[i])) continue;
            const reference::D3 p(gb.position.x[i], gb.position.y[i], gb.position.z[i]);
            points.push_back(p);
            z_lo = std::min(z_lo, cam.viewDepth(p));
            z_hi = std::max(z_hi, cam.viewDepth(p));
          }
        }
        for (size_t k = 0; k < rig.lights.size(); ++k) {
          const reference::RefLight& l = rig.lights[k];
          if (l.type == LightType::Distant) {
            if (!points.empty()) {
              EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), uint32_t(k)));
            }
            continue;
          }
          bool reaches = false;
          for (const reference::D3& p : points) {
            const double d = glm::length(l.q - p);
            if (!(d < l.radius * (1.0 - 1e-4))) continue;
            if (l.type == LightType::Spot &&
                !(glm::dot((p - l.q) / d, l.s) > l.cos_outer + 1e-4)) continue;
            reaches = true;
            break;
          }
          for (const std::vector<uint32_t>* list : {&listed, &in_clusters}) {
            if (reaches) {
              ++reached;
              EXPECT_TRUE(std::binary_search(list->begin(), list->end(), uint32_t(k)))
                  << "light " << k << " reaches a pixel of the tile but is not listed";
            }
          }
          if (!std::binary_search(listed.begin(), listed.end(), uint32_t(k))) continue;
          // Listed: its sphere meets the tile's frustum slab.
          ASSERT_FALSE(points.empty()) << "light " << k << " listed in an empty tile";
          const reference::D3 c = l.q - cam.eye;
          const double X = glm::dot(c, cam.right), Y = glm::dot(c, cam.up), Z = glm::dot(c, cam.forward);
          // A spot light may be bounded by a tighter sphere around its cone
          // (lightBound): no larger than the influence ball, and holding its
          // apex, so inside the ball of twice the radius.
          const double r = l.radius * (l.type == LightType::Spot ? 2.0 : 1.0) * (1.0 + 1e-3);
          EXPECT_GE(Z + r, z_lo * (1.0 - 1e-4)) << "light " << k << " wholly in front of the tile, type " << int(l.type);
          EXPECT_LE(Z - r, z_hi * (1.0 + 1e-4)) << "light " << k << " wholly behind the tile";
          // A sphere reaching the eye plane projects without bound: listing it
          // anywhere is conservative.
          if (Z - r <= 1e-3 * r) continue;
          auto ndc_x = [&](double px) { return (2.0 * px / kW - 1.0) * cam.half_w; };
          auto ndc_y = [&](double py) { return (1.0 - 2.0 * py / kH) * cam.half_h; };
          const double a0 = ndc_x(tx * tile - 1.0), a1 = ndc_x(std::min(kW, (tx + 1) * tile) + 1.0);
          const double b0 = ndc_y(std::min(kH, (ty + 1) * tile) + 1.0), b1 = ndc_y(ty * tile - 1.0);
          // Signed distances to the planes X = a Z and Y = b Z (inside positive).
          EXPECT_GE((X - a0 * Z) / std::sqrt(1 + a0 * a0), -r) << "light " << k << " left of the tile";
          EXPECT_GE((a1 * Z - X) / std::sqrt(1 + a1 * a1), -r) << "light " << k << " right of the tile, type " << int(l.type);
          EXPECT_GE((Y - b0 * Z) / std::sqrt(1 + b0 * b0), -r) << "light " << k << " below the tile";
          EXPECT_GE((b1 * Z - Y) / std::sqrt(1 + b1 * b1), -r) << "light " << k << " above the tile";
        }
      }
    }
    EXPECT_GT(reached, size_t(grid.count())) << "the lights reach the tiles";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, CullingKernel,
                         ::testing::Values(KernelIsa::Scalar, KernelIsa::Avx2, KernelIsa::Avx512),
                         [](const ::testing::TestParamInfo<KernelIsa>& i) {
                           return std::string(isaName(i.param));
                         });

// A rect of the whole image contains every point; this bounds it from the
// other side. The sphere's exact projection, in double, grown by twice the
// margins lighting/light_rects_kernel.inc states (radius: 1e-5 of itself and
// 1e-6 of the view transform's term magnitudes; tangents: 1e-5 of the
// largest; one pixel), must contain the rect, and a sphere whose grown
// projection misses the image must have none. Spheres within 1e-3 of their
// radius of the eye plane may cover anything.
void expectRectWithinGrownProjection(const std::optional<LightRect>& rect,
                                     const PreparedLight& light, const FrameCamera& cam,
                                     const LightingTileGrid& grid, int sphere) {
  const glm::dmat4 view(cam.world_to_view);
  const glm::dvec3 centre(light.position);
  const glm::dvec3 cv = glm::dvec3(view * glm::dvec4(centre, 1.0));
  double terms = 0.0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) terms += std::fabs(view[c][r] * centre[c]);
    terms += std::fabs(view[3][r]);
  }
  const double grown = double(light.radius) * (1.0 + 2e-5) + 2e-6 * terms;
  const double d = -cv.z, w = cam.width, h = cam.height;
  const double x_scale = 0.5 * w / cam.half_width, y_scale = 0.5 * h / cam.half_height;
  double x0, x1, y0, y1;
  if (cam.camera.projection == ProjectionType::Orthographic) {
    x0 = (cv.x - grown) * x_scale + 0.5 * w - 2.0;
    x1 = (cv.x + grown) * x_scale + 0.5 * w + 2.0;
    y0 = 0.5 * h - (cv.y + grown) * y_scale - 2.0;
    y1 = 0.5 * h - (cv.y - grown) * y_scale + 2.0;
  } else {
    if (d + grown <= 0.0) {  // behind the eye
      EXPECT_FALSE(rect.has_value()) << "sphere " << sphere;
      return;
    }
    if (d - grown <= 1e-3 * grown) return;
    const double den = (d - grown) * (d + grown);
    const auto tangents = [&](double c, double& t0, double& t1) {
      const double root = grown * std::sqrt(c * c + den);
      t0 = (c * d - root) / den;
      t1 = (c * d + root) / den;
      const double margin = 2e-5 * std::max(std::fabs(t0), std::fabs(t1));
      t0 -= margin;
      t1 += margin;
    };
    double tx0, tx1, ty0, ty1;
    tangents(cv.x, tx0, tx1);
    tangents(cv.y, ty0, ty1);
    x0 = tx0 * x_scale + 0.5 * w - 2.0;
    x1 = tx1 * x_scale + 0.5 * w + 2.0;
    y0 = 0.5 * h - ty1 * y_scale - 2.0;
    y1 = 0.5 * h - ty0 * y_scale + 2.0;
  }
  if (x1 < 0.0 || y1 < 0.0 || x0 > w - 1.0 || y0 > h - 1.0) {
    EXPECT_FALSE(rect.has_value()) << "sphere " << sphere << " cannot be seen";
    return;
  }
  if (!rect) return;  // containment, checked by the caller, decides whether it may be empty
  const auto tile_x = [&](double x) { return int(std::clamp(x, 0.0, w - 1.0)) / grid.tile; };
  const auto tile_y = [&](double y) { return int(std::clamp(y, 0.0, h - 1.0)) / grid.tile; };
  EXPECT_GE(rect->tx0, tile_x(x0)) << "sphere " << sphere;
  EXPECT_LE(rect->tx1, tile_x(x1)) << "sphere " << sphere;
  EXPECT_GE(rect->ty0, tile_y(y0)) << "sphere " << sphere;
  EXPECT_LE(rect->ty1, tile_y(y1)) << "sphere " << sphere;
  EXPECT_GE(rect->lo, d - grown - 1e-6 * std::fabs(d)) << "sphere " << sphere;
  EXPECT_LE(rect->hi, d + grown + 1e-6 * std::fabs(d)) << "sphere " << sphere;
}

// Every point of a light's sphere that a camera sees lands in a tile of its
// rect, at a depth in its interval; every ISA gives the same rect bit for bit.
// The points and their projection are computed in double from the light's
// float position and the camera's float matrix, for cameras near the origin
// and far from it (where the float view transform rounds most). Each rect
// is also bounded from outside (expectRectWithinGrownProjection).
TEST(LightCulling, LightRectContainsEverySeenPointOfItsSphere) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  struct Setup {
    ProjectionType projection;
    float yfov;
    int width, height, tile;
    float offset;  // the camera's distance from the world origin, roughly
  };
  const Setup setups[] = {{ProjectionType::Perspective, 1.0f, 320, 180, 16, 0.0f},
                          {ProjectionType::Perspective, 0.2f, 640, 100, 7, 0.0f},
                          {ProjectionType::Orthographic, 0.0f, 200, 150, 32, 0.0f},
                          {ProjectionType::Perspective, 1.0f, 320, 180, 16, 1e5f},
                          {ProjectionType::Orthographic, 0.0f, 200, 150, 16, 1e5f}};
  for (const Setup& setup : setups) {
    Camera c;
    c.projection = setup.projection;
    c.yfov = setup.yfov;
    c.xmag = 10.0f;
    c.ymag = 7.5f;
    c.camera_to_world = glm::rotate(Mat4(1.0f), 0.4f, Vec3(0.3f, 1.0f, 0.2f));
    c.camera_to_world[3] = Vec4(2.0f + setup.offset, 3.0f, 4.0f - 0.5f * setup.offset, 1.0f);
    const FrameCamera cam = makeFrameCamera(c, setup.width, setup.height);
    const LightingTileGrid grid(setup.width, setup.height, setup.tile);
    const Mat4 view_to_world = glm::inverse(cam.world_to_view);
    int seen_points = 0;
    for (int s = 0; s < 400; ++s) {
      // View-space centres around the frustum, some behind the eye or
      // straddling its plane; radii from 1 cm to 20 m.
      const Vec3 centre_view(60.0f * u(rng) - 30.0f, 40.0f * u(rng) - 20.0f,
                             65.0f * u(rng) - 60.0f);
      const float radius = 0.01f * std::pow(2000.0f, u(rng));
      PreparedLight light{};
      light.type = LightType::Point;
      light.position = Vec3(view_to_world * Vec4(centre_view, 1.0f));
      light.radius = radius;
      const std::optional<LightRect> rect = lightTileRect(light, cam, grid);
      for (KernelIsa isa : {KernelIsa::Avx2, KernelIsa::Avx512}) {
        if (!kernelAvailable(isa)) continue;
        const std::optional<LightRect> other = lightTileRect(light, cam, grid, isa);
        ASSERT_EQ(other.has_value(), rect.has_value()) << isaName(isa);
        if (!rect) continue;
        EXPECT_EQ(std::memcmp(&*other, &*rect, sizeof(LightRect)), 0)
            << isaName(isa) << " sphere " << s;
      }
      expectRectWithinGrownProjection(rect, light, cam, grid, s);
      for (int k = 0; k < 300; ++k) {
        // A point of the ball: on its surface for half of them.
        Vec3 dir(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f);
        if (glm::length(dir) < 1e-3f) continue;
        dir = glm::normalize(dir);
        const double reach = k % 2 ? double(radius) : double(radius) * std::cbrt(double(u(rng)));
        const glm::dvec3 world = glm::dvec3(light.position) + glm::dvec3(dir) * reach;
        const glm::dvec3 p = glm::dvec3(glm::dmat4(cam.world_to_view) * glm::dvec4(world, 1.0));
        const double depth = -p.z;
        double px, py;
        if (setup.projection == ProjectionType::Perspective) {
          if (depth <= 1e-3) continue;
          px = (p.x / depth / cam.half_width + 1.0) * 0.5 * setup.width;
          py = (1.0 - p.y / depth / cam.half_height) * 0.5 * setup.height;
        } else {
          px = (p.x / cam.half_width + 1.0) * 0.5 * setup.width;
          py = (1.0 - p.y / cam.half_height) * 0.5 * setup.height;
        }
        if (!(px >= 0.0 && px < setup.width && py >= 0.0 && py < setup.height)) continue;
        ++seen_points;
        ASSERT_TRUE(rect.has_value()) << "sphere " << s << " point at pixel " << px << "," << py;
        const int tx = int(px) / setup.tile, ty = int(py) / setup.tile;
        ASSERT_TRUE(tx >= rect->tx0 && tx <= rect->tx1 && ty >= rect->ty0 && ty <= rect->ty1)
            << "sphere " << s << " pixel " << px << "," << py << " tile " << tx << "," << ty
            << " rect " << rect->tx0 << ".." << rect->tx1 << " x " << rect->ty0 << ".."
            << rect->ty1;
        ASSERT_TRUE(depth >= rect->lo && depth <= rect->hi) << "sphere " << s;
      }
    }
    EXPECT_GT(seen_points, 10000);  // the spheres really are in view
  }
}

TEST(LightCulling, SpotBoundContainsItsConeSector) {
  // Random points of the spherical sector (apex, axis, outer angle, radius)
  // lie inside lightBound's sphere, for narrow and wide cones.
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int k = 0; k < 200; ++k) {
    Light l;
    l.type = LightType::Spot;
    l.position = Vec3(u(rng), u(rng), u(rng)) * 10.0f;
    l.direction = glm::normalize(Vec3(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f));
    l.outer_cone = 0.05f + 1.5f * u(rng);
    l.range = 1.0f + 10.0f * u(rng);
    LightSet set = prepareLights({l}, Vec3(0.0f), AmbientMode::Seed);
    const PreparedLight& p = set.lights[0];
    const LightBound b = lightBound(p);
    EXPECT_LE(b.radius, p.radius * 1.0002f);
    const Vec3 a = std::abs(p.direction.x) < 0.9f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 t1 = glm::normalize(glm::cross(p.direction, a)), t2 = glm::cross(p.direction, t1);
    for (int j = 0; j < 200; ++j) {
      const float theta = l.outer_cone * std::sqrt(u(rng)), phi = 6.2831853f * u(rng);
      const float r = p.radius * std::cbrt(u(rng));
      const Vec3 dir = std::cos(theta) * p.direction +
                       std::sin(theta) * (std::cos(phi) * t1 + std::sin(phi) * t2);
      const Vec3 q = p.position + r * dir;
      ASSERT_LE(glm::length(q - b.centre), b.radius * 1.0001f + 1e-5f);
    }
  }
}

}  // namespace
}  // namespace tessera
