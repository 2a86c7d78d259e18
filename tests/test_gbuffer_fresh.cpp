// A G-buffer of fresh memory (GBuffer::reshape returns true: the planes
// whose empty value is zero are all zero bits) is not written where a whole
// 64-byte line of a plane shows no primitive. Whatever the buffer held
// before -- fresh memory, the last frame, a caller's scribbles, another
// shape of the same pixel count -- the pass must leave the same planes, and
// every empty pixel must hold the empty values GBuffer::allocate gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "frame_equality.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "gbuffer/resolve.h"
#include "random_triangles.h"

namespace tessera {
namespace {

// Neither a multiple of 16 floats nor of the tile sizes; each plane over
// 1 MiB, so it is a mapping of its own (core/huge_pages.h), always fresh
// memory when new (smaller ones may be reused blocks, never claimed zero).
constexpr int kW = 643, kH = 421;

std::vector<Plane<float>*> zeroPlanes(GBuffer& g) {
  std::vector<Plane<float>*> planes = {&g.shininess};
  for (Plane3* p : {&g.position, &g.normal, &g.ka, &g.kd, &g.ks, &g.ke, &g.gouraud})
    for (Plane<float>* c : {&p->x, &p->y, &p->z}) planes.push_back(c);
  return planes;
}

bool allZeroBits(const Plane<float>& p) {
  for (size_t i = 0; i < p.size(); ++i) {
    uint32_t bits;
    std::memcpy(&bits, &p[i], sizeof(bits));
    if (bits != 0) return false;
  }
  return true;
}

// Every plane of every pixel set to bits that are no value the pass writes
// at an empty pixel (NaNs and garbage), as a caller might leave them.
void scribble(GBuffer& g, uint32_t seed) {
  uint32_t state = seed * 2654435761u + 1u;
  for (Plane<float>* p : zeroPlanes(g)) {
    for (size_t i = 0; i < p->size(); ++i) {
      state ^= state << 13;  // xorshift32
      state ^= state >> 17;
      state ^= state << 5;
      const uint32_t bits = state | 0x7f800001u;  // a NaN
      std::memcpy(&(*p)[i], &bits, sizeof(bits));
    }
  }
  for (size_t i = 0; i < g.pixelCount(); ++i) {
    g.depth[i] = 0.5f;
    g.view_depth[i] = 3.0f;
    g.visibility[i] = 7u;
    g.material[i] = 5u;
  }
}

// The contract at empty pixels, checked on the planes themselves.
void expectEmptyValuesWhereEmpty(GBuffer& g, const std::string& what) {
  size_t empty = 0, wrong = 0;
  const std::vector<Plane<float>*> zeros = zeroPlanes(g);
  for (size_t i = 0; i < g.pixelCount(); ++i) {
    if (isCovered(g.visibility[i])) continue;
    ++empty;
    bool ok = g.depth[i] == -1.0f && g.view_depth[i] == std::numeric_limits<float>::infinity() &&
              g.material[i] == kNoMaterial;
    for (const Plane<float>* p : zeros) {
      if (p->empty()) continue;  // the Gouraud planes when not asked for
      uint32_t bits;
      std::memcpy(&bits, &(*p)[i], sizeof(bits));
      ok = ok && bits == 0;
    }
    wrong += !ok;
  }
  EXPECT_GT(empty, 0u) << what;
  EXPECT_EQ(wrong, 0u) << what << ": empty pixels without the empty values";
}


// A few hundred random triangles: covered pixels, empty pixels between
// them, and whole empty 16-pixel lines (the ones a fresh buffer skips).
struct SparseFrame {
  FrameCamera camera;
  FrameGeometry geometry;
};

SparseFrame sparseFrame(bool gouraud) {
  const Scene scene = randomTriangleScene(120, 91u, 1.2f);
  SparseFrame f;
  f.camera = makeFrameCamera(*scene.camera, kW, kH);
  Expected<FrameGeometry> g = buildFrameGeometry(scene, f.camera);
  EXPECT_TRUE(bool(g));
  if (g) f.geometry = std::move(*g);
  if (gouraud) addRandomGouraudColours(f.geometry, 3u);
  return f;
}

TEST(GBufferFresh, ReshapeClaimsZerosOnlyWhenThePlanesHoldThem) {
  for (bool per_pixel : {false, true}) {
    for (bool gouraud : {false, true}) {
      const std::string what = std::string(per_pixel ? "per-pixel" : "table") +
                               (gouraud ? ", gouraud" : "");
      GBuffer g;
      // New planes of their own mappings: fresh, and all zero.
      ASSERT_TRUE(g.reshape(kW, kH, gouraud, per_pixel)) << what;
      EXPECT_EQ(g.hasPerPixelCoefficients(), per_pixel) << what;
      EXPECT_EQ(g.ka.x.size(), per_pixel ? size_t(kW) * kH : 0u) << what;
      EXPECT_EQ(g.material.size(), size_t(kW) * kH) << what;
      for (Plane<float>* p : zeroPlanes(g)) EXPECT_TRUE(allZeroBits(*p)) << what;
      scribble(g, 1u);
      EXPECT_FALSE(g.reshape(kW, kH, gouraud, per_pixel)) << "same shape: the memory is kept as it is";
      // The same pixel count in another shape keeps the (scribbled) memory.
      EXPECT_FALSE(g.reshape(kH, kW, gouraud, per_pixel)) << what;
      EXPECT_EQ(g.width, kH);
      // Asking for the Gouraud or coefficient planes newly: they are fresh,
      // the others not.
      if (!gouraud) {
        EXPECT_FALSE(g.reshape(kH, kW, true, per_pixel)) << what;
      }
      EXPECT_FALSE(g.reshape(kH, kW, true, !per_pixel)) << what;
      EXPECT_EQ(g.hasPerPixelCoefficients(), !per_pixel) << what;
    }
  }
}

TEST(GBufferFresh, FreshReusedAndScribbledBuffersGetTheSamePlanes) {
  std::vector<raster::RasterIsa> isas = {raster::RasterIsa::Reference, raster::RasterIsa::Scalar};
  if (raster::rasterIsaAvailable(raster::RasterIsa::Avx512))
    isas.push_back(raster::RasterIsa::Avx512);  // with the SIMD resolve kernel
  for (bool gouraud : {false, true}) {
    const SparseFrame f = sparseFrame(gouraud);
    for (raster::RasterIsa isa : isas) {
      // The per-pixel coefficient planes on one tile size (the table's
      // frames have none to write).
      for (int tile : {16, 24, 64, -64}) {
        RasterSettings s;
        s.tile_size = std::abs(tile);
        s.per_pixel_coefficients = tile < 0;
        s.gouraud = gouraud;
        s.isa = isa;
        const std::string what = std::string(raster::rasterIsaName(isa)) + ", tile " +
                                 std::to_string(tile) + (gouraud ? ", gouraud" : "") +
                                 (s.per_pixel_coefficients ? ", per-pixel" : "");
        GBuffer fresh;
        renderGBuffer(f.geometry, f.camera, s, fresh);
        expectEmptyValuesWhereEmpty(fresh, what + ", fresh");
        // The frame has whole empty lines of 16 pixels, and covered pixels.
        size_t empty_lines = 0, covered = 0;
        for (int y = 0; y < kH; ++y) {
          for (int x0 = 0; x0 + 16 <= kW; x0 += 16) {
            bool any = false;
            for (int x = x0; x < x0 + 16; ++x) any = any || isCovered(fresh.visibility[fresh.index(x, y)]);
            empty_lines += !any;
          }
          for (int x = 0; x < kW; ++x) covered += isCovered(fresh.visibility[fresh.index(x, y)]);
        }
        ASSERT_GT(empty_lines, 100u) << what;
        ASSERT_GT(covered, size_t(kW * kH) / 10) << what;

        GBuffer again;  // the same buffer, rendered twice (reused memory, the last frame in it)
        renderGBuffer(f.geometry, f.camera, s, again);
        renderGBuffer(f.geometry, f.camera, s, again);
        expectSameGBuffer(again, fresh, what + ", reused");

        GBuffer scribbled;  // allocated, then overwritten by a caller
        scribbled.allocate(kW, kH, gouraud);
        scribble(scribbled, 2u);
        renderGBuffer(f.geometry, f.camera, s, scribbled);
        expectSameGBuffer(scribbled, fresh, what + ", scribbled");

        GBuffer other_shape;  // the same pixel count transposed: the memory is kept
        other_shape.allocate(kH, kW, gouraud);
        scribble(other_shape, 3u);
        renderGBuffer(f.geometry, f.camera, s, other_shape);
        expectSameGBuffer(other_shape, fresh, what + ", other shape");
        expectEmptyValuesWhereEmpty(other_shape, what + ", other shape");
      }
    }
  }
}

TEST(GBufferFresh, RegionRenderOnFreshOrScribbledMemoryIsTheSame) {
  const SparseFrame f = sparseFrame(false);
  RasterSettings s;
  s.tile_size = 32;
  s.only = PixelRect{40, 20, 150, 100};  // tiles outside are cleared to the empty values
  GBuffer fresh, scribbled;
  renderGBuffer(f.geometry, f.camera, s, fresh);
  scribbled.allocate(kW, kH, false);
  scribble(scribbled, 4u);
  renderGBuffer(f.geometry, f.camera, s, scribbled);
  expectSameGBuffer(scribbled, fresh, "region");
  expectEmptyValuesWhereEmpty(fresh, "region, fresh");
}

// A 64x64 tile showing thousands of distinct primitives (triangles of about
// a pixel): the resolve's per-tile primitive table grows past its initial
// size mid-tile. Every covered pixel's normal must be its own triangle's
// interpolated vertex normal, computed here from the ray-triangle
// intersection in double: a pixel given a neighbour's entry (the vertex
// normals are random per triangle) would show a different normal.
TEST(GBufferFresh, TilesOfThousandsOfPrimitivesResolveEachPixelsOwn) {
  constexpr int kSide = 128;
  Scene scene;
  scene.materials.push_back(phongMaterial(Vec3(0.8f), Vec3(0.2f), 8.0f));
  scene.meshes.emplace_back();
  scene.instances.push_back({0, Mat4(1.0f)});
  Mesh& mesh = scene.meshes[0];
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  constexpr int kCells = 100;  // 20,000 triangles over the view, about 1.6 px^2 each
  constexpr float kCell = 6.0f / kCells;
  std::vector<float> jitter((kCells + 1) * (kCells + 1));
  for (float& j : jitter) j = 0.02f * u(rng);  // not coplanar: a neighbour's plane differs
  auto corner = [&](int i, int j) {
    return Vec3(-3.0f + kCell * float(i), -3.0f + kCell * float(j),
                -5.0f + jitter[size_t(j) * (kCells + 1) + size_t(i)]);
  };
  for (int j = 0; j < kCells; ++j) {
    for (int i = 0; i < kCells; ++i) {
      const Vec3 quad[2][3] = {{corner(i, j), corner(i + 1, j), corner(i + 1, j + 1)},
                               {corner(i, j), corner(i + 1, j + 1), corner(i, j + 1)}};
      for (const auto& tri : quad) {
        for (const Vec3& p : tri) {
          mesh.indices.push_back(uint32_t(mesh.positions.size()));
          mesh.positions.push_back(p);
          mesh.normals.push_back(glm::normalize(Vec3(u(rng), u(rng), 1.2f)));
        }
      }
    }
  }
  Camera cam;
  cam.yfov = 1.0f;
  scene.camera = cam;
  const FrameCamera camera = makeFrameCamera(*scene.camera, kSide, kSide);
  Expected<FrameGeometry> g = buildFrameGeometry(scene, camera);
  ASSERT_TRUE(bool(g));
  std::vector<raster::RasterIsa> isas = {raster::RasterIsa::Scalar};
  if (raster::rasterIsaAvailable(raster::RasterIsa::Avx512)) isas.push_back(raster::RasterIsa::Avx512);
  for (raster::RasterIsa isa : isas) {
    RasterSettings s;
    s.tile_size = 64;
    s.isa = isa;
    GBuffer gb;
    renderGBuffer(*g, camera, s, gb);
    std::vector<uint32_t> distinct;
    size_t checked = 0, wrong = 0;
    for (int y = 0; y < kSide; ++y) {
      for (int x = 0; x < kSide; ++x) {
        const size_t p = gb.index(x, y);
        ASSERT_TRUE(isCovered(gb.visibility[p])) << x << "," << y;
        const uint32_t prim = primitiveOf(gb.visibility[p]);
        if (x < 64 && y < 64) distinct.push_back(prim);
        // The pixel centre's ray and the triangle, Moller-Trumbore in double.
        const double a = (2.0 * (x + 0.5) / kSide - 1.0) * camera.half_width;
        const double b = (1.0 - 2.0 * (y + 0.5) / kSide) * camera.half_height;
        const DVec3 d = DVec3(camera.forward) + a * DVec3(camera.right) + b * DVec3(camera.up);
        const uint32_t* idx = &g->vertices[3 * size_t(prim)];
        const DVec3 p0(g->world_position[idx[0]]), p1(g->world_position[idx[1]]),
            p2(g->world_position[idx[2]]);
        const DVec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
        const double det = glm::dot(e1, pv);
        const DVec3 tv = DVec3(camera.eye) - p0, qv = glm::cross(tv, e1);
        double b1 = glm::dot(tv, pv) / det, b2 = glm::dot(d, qv) / det;
        b1 = std::clamp(b1, 0.0, 1.0);
        b2 = std::clamp(b2, 0.0, 1.0 - b1);  // samples snapped a hair outside
        const double b0 = 1.0 - b1 - b2;
        const DVec3 n = glm::normalize(b0 * DVec3(g->world_normal[idx[0]]) +
                                       b1 * DVec3(g->world_normal[idx[1]]) +
                                       b2 * DVec3(g->world_normal[idx[2]]));
        const DVec3 got(gb.normal.x[p], gb.normal.y[p], gb.normal.z[p]);
        ++checked;
        wrong += glm::length(got - n) > 2e-2;
      }
    }
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    EXPECT_GT(distinct.size(), 1500u) << "the first tile shows this many primitives";
    EXPECT_EQ(checked, size_t(kSide) * kSide);
    EXPECT_EQ(wrong, 0u) << raster::rasterIsaName(isa);
  }
}

// Thread CPU time costs a system call per scope (gbuffer/pass_clock.h), so
// the pass measures it only when asked; either way it draws the same pixels.
TEST(GBufferFresh, ThreadCpuTimesOnlyWhenAsked) {
  const SparseFrame f = sparseFrame(false);
  RasterSettings plain, timed;
  timed.thread_cpu_times = true;
  GBuffer a, b;
  const GBufferPassStats sa = renderGBuffer(f.geometry, f.camera, plain, a);
  const GBufferPassStats sb = renderGBuffer(f.geometry, f.camera, timed, b);
  EXPECT_GT(sa.busy_ms, 0.0);
  EXPECT_EQ(sa.cpu_ms, 0.0);
  EXPECT_EQ(sa.bin_cpu_ms, 0.0);
  EXPECT_EQ(sa.walk_cpu_ms, 0.0);
  EXPECT_EQ(sa.resolve_cpu_ms, 0.0);
  EXPECT_GT(sb.cpu_ms, 0.0);
  EXPECT_GT(sb.walk_cpu_ms, 0.0);
  EXPECT_GT(sb.resolve_cpu_ms, 0.0);
  // The tile walks and resolves are scopes inside the tile tasks, which
  // the pass's CPU time sums together with binning.
  EXPECT_LE(sb.walk_cpu_ms + sb.resolve_cpu_ms + sb.bin_cpu_ms, sb.cpu_ms + 1e-6);
  expectSameGBuffer(a, b, "thread CPU times on and off");
}

}  // namespace
}  // namespace tessera
