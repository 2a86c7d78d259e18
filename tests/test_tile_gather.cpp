// The shading step reading the G-buffer where it lies and writing the image
// itself (lighting/shade_tile.h: gatherSpan, composeSpan), shading spans of
// tiles that share a light list (lighting/lighting_pass.cpp), against the
// plain forms they replace: the planes copied element by element into the
// scratch, tileViewVectors, composeTile, and every tile shaded on its own
// from those. The results must be the same bits, in every instruction set.
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "lighting/lighting_pass.h"
#include "lighting/tile_rows.h"
#include "lighting_fixtures.h"

namespace tessera {
namespace {

class TileGather : public ::testing::TestWithParam<KernelIsa> {
 protected:
  void SetUp() override {
    if (!kernelAvailable(GetParam())) GTEST_SKIP() << "instruction set not available";
  }
};

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

// Random planes of a width x height image with random coverage (some rows
// whole, some empty), and a span of it at an odd offset and width. The
// coefficients (data[6 ..]) are those of a few random materials, each
// pixel's material random (rows 0 and 5 changing pixel by pixel, the others
// in runs), and the view reads them from the per-pixel planes or, with
// `table`, from the material plane and table (TilePlanes): the same values
// either way. Empty pixels hold kNoMaterial, and a few covered ones a
// material past the table's end, whose coefficients are zero (nothing may
// be read for either).
struct Planes {
  int width = 53, height = 9;
  std::vector<uint32_t> visibility, material;
  std::vector<float> data[19];  // position, normal, shininess, ka, kd, ks, ke
  std::vector<SurfaceCoefficients> table;
  TilePlanes view{};
  SpanRect rect{3, 1, 40, 8, 53};

  Planes(uint32_t seed, bool from_table) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f);
    for (auto& d : data) {
      d.resize(size_t(width * height));
      for (float& v : d) v = u(rng);
    }
    table.resize(5);
    for (SurfaceCoefficients& c : table) {
      for (Vec3* v : {&c.ka, &c.kd, &c.ks, &c.ke}) *v = Vec3(u(rng), u(rng), u(rng));
      c.shininess = std::abs(u(rng)) * 40.0f;
    }
    material.resize(size_t(width * height));
    std::uniform_int_distribution<uint32_t> pick(0, uint32_t(table.size() - 1));
    uint32_t run = 0;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        if (y == 0 || y == 5 || x % 13 == 0) run = pick(rng);
        const size_t q = size_t(y * width + x);
        material[q] = run;
        const SurfaceCoefficients& c = table[run];
        data[6][q] = c.shininess;
        for (int k = 0; k < 3; ++k) {
          data[7 + k][q] = c.ka[k];
          data[10 + k][q] = c.kd[k];
          data[13 + k][q] = c.ks[k];
          data[16 + k][q] = c.ke[k];
        }
      }
    }
    std::bernoulli_distribution covered(0.7);
    visibility.resize(size_t(width * height));
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        visibility[size_t(y * width + x)] =
            y == 2 || (y != 4 && covered(rng)) ? uint32_t(x + y) : kNoPrimitive;
    for (size_t q = 0; q < material.size(); ++q) {
      if (visibility[q] == kNoPrimitive) {
        material[q] = kNoMaterial;
      } else if (q % 17 == 0) {
        material[q] = uint32_t(table.size()) + 2;
        for (int k = 6; k < 19; ++k) data[k][q] = 0.0f;
      }
    }
    view.visibility = visibility.data();
    for (int c = 0; c < 3; ++c) {
      view.position[c] = data[c].data();
      view.normal[c] = data[3 + c].data();
      if (from_table) continue;
      view.ka[c] = data[7 + c].data();
      view.kd[c] = data[10 + c].data();
      view.ks[c] = data[13 + c].data();
      view.ke[c] = data[16 + c].data();
    }
    view.shininess = from_table ? nullptr : data[6].data();
    view.material = material.data();
    view.table = reinterpret_cast<const float*>(table.data());
    view.table_size = uint32_t(table.size());
  }
  bool covered(size_t p) const { return visibility[p] != kNoPrimitive; }
  bool inRect(size_t p) const {
    const int x = int(p % size_t(width)), y = int(p / size_t(width));
    return x >= rect.x0 && x < rect.x1 && y >= rect.y0 && y < rect.y1;
  }
};

// The vectors cover the span's pixels once each, and say which are covered;
// the shaded vectors' covered lanes hold the planes' values, and their view
// vectors are tileViewVectors' for those positions (or the constant view).
TEST_P(TileGather, GatherSpanHoldsThePlanesAndViewVectorsOfTheCoveredPixels) {
  const KernelIsa isa = GetParam();
  for (uint32_t seed : {1u, 2u, 3u, 4u}) {
    const Planes p(seed, seed % 2 == 0);
    const float eye[3] = {0.3f, -0.7f, 5.0f}, view[3] = {0.0f, 0.6f, 0.8f};
    for (bool ortho : {false, true}) {
      const float alpha_scale = ortho ? 4.0f : 1.0f;
      auto in = std::make_unique<TileShadingInput>();
      std::vector<TileVector> vectors(kMaxTilePixels);
      int covered = -1;
      const int n = gatherSpan(isa, p.view, p.rect, alpha_scale, ortho ? nullptr : eye, view,
                               *in, vectors.data(), &covered);
      std::vector<int> seen(p.visibility.size(), 0);
      int want_covered = 0, shaded_lanes = 0;
      for (size_t q = 0; q < p.visibility.size(); ++q)
        want_covered += p.inRect(q) && p.covered(q) ? 1 : 0;
      EXPECT_EQ(covered, want_covered);
      // The plain view vectors of every slot's position.
      auto plain = std::make_unique<TileShadingInput>(*in);
      tileViewVectors(isa, eye, *plain);
      for (int j = 0; j < n; ++j) {
        const TileVector& v = vectors[size_t(j)];
        for (int lane = 0; lane < 32; ++lane) {
          if (!(v.lanes >> lane & 1u)) {
            ASSERT_FALSE(v.covered >> lane & 1u);
            continue;
          }
          const size_t q = v.image + size_t(lane);
          ASSERT_TRUE(p.inRect(q)) << q;
          ++seen[q];
          ASSERT_EQ(bool(v.covered >> lane & 1u), p.covered(q)) << q;
          if (!p.covered(q)) continue;
          const int k = v.slot + lane;
          ++shaded_lanes;
          ASSERT_LT(k, in->count);
          const float* const got[7] = {in->px, in->py, in->pz, in->nx, in->ny, in->nz, in->alpha};
          for (int a = 0; a < 6; ++a) ASSERT_TRUE(sameBits(got[a][k], p.data[a][q])) << a;
          ASSERT_TRUE(sameBits(in->alpha[k], alpha_scale * p.data[6][q]));
          const float* const want_v[3] = {ortho ? nullptr : plain->vx, ortho ? nullptr : plain->vy,
                                          ortho ? nullptr : plain->vz};
          const float* const got_v[3] = {in->vx, in->vy, in->vz};
          for (int c = 0; c < 3; ++c)
            ASSERT_TRUE(sameBits(got_v[c][k], ortho ? view[c] : want_v[c][k])) << c;
        }
      }
      EXPECT_EQ(shaded_lanes, want_covered);
      EXPECT_EQ(in->count % kTileBlock, 0);
      for (size_t q = 0; q < seen.size(); ++q) ASSERT_EQ(seen[q], p.inRect(q) ? 1 : 0) << q;
    }
  }
}

// composeSpan writes every pixel of the span once: composeTile's colour of
// the gathered materials, A = 1 and the count at covered pixels, zeros at
// the others, nothing outside the span.
TEST_P(TileGather, ComposeSpanWritesTheComposedColourAndZerosElsewhere) {
  const KernelIsa isa = GetParam();
  for (bool from_table : {false, true}) {
  SCOPED_TRACE(from_table ? "material table" : "per-pixel planes");
  const Planes p(7, from_table);
  auto in = std::make_unique<TileShadingInput>();
  std::vector<TileVector> vectors(kMaxTilePixels);
  int covered = 0;
  const float eye[3] = {0.3f, -0.7f, 5.0f}, view[3] = {0.0f, 0.0f, 1.0f};
  const int n = gatherSpan(isa, p.view, p.rect, 1.0f, eye, view, *in, vectors.data(), &covered);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  auto sums = std::make_unique<TileShadingOutput>();
  for (float* a : {sums->d_r, sums->d_g, sums->d_b, sums->s_r, sums->s_g, sums->s_b, sums->a_r,
                   sums->a_g, sums->a_b})
    for (int i = 0; i < kTileArray; ++i) a[i] = u(rng);
  // The plain form: every slot's materials gathered, composeTile.
  auto m = std::make_unique<TileMaterial>();
  float* const mats[12] = {m->ka_r, m->ka_g, m->ka_b, m->kd_r, m->kd_g, m->kd_b,
                           m->ks_r, m->ks_g, m->ks_b, m->ke_r, m->ke_g, m->ke_b};
  for (float* a : mats) std::fill_n(a, kTileArray, 0.0f);
  for (int j = 0; j < n; ++j) {
    const TileVector& v = vectors[size_t(j)];
    for (int lane = 0; lane < 32; ++lane)
      if (v.covered >> lane & 1u)
        for (int c = 0; c < 12; ++c) mats[c][v.slot + lane] = p.data[7 + c][v.image + size_t(lane)];
  }
  const float ambient[3] = {0.05f, 0.1f, 0.2f};
  auto want = std::make_unique<TileColour>();
  composeTile(isa, ambient, *m, *sums, in->count, *want);
  // background_ba_zero: B and A are left as they were (-9 here) at the
  // background, everything else as without it.
  for (int variant = 0; variant < 4; ++variant) {
    const bool with_count = (variant & 1) != 0, background_ba_zero = (variant & 2) != 0;
    std::vector<float> img[5];
    for (auto& plane : img) plane.assign(p.visibility.size(), -9.0f);
    const SpanImage image{img[0].data(), img[1].data(), img[2].data(), img[3].data(),
                          with_count ? img[4].data() : nullptr, 7.0f, background_ba_zero};
    composeSpan(isa, ambient, p.view, vectors.data(), n, *sums, image);
    streamFence();
    const float ba_background = background_ba_zero ? -9.0f : 0.0f;
    for (int j = 0; j < n; ++j) {
      const TileVector& v = vectors[size_t(j)];
      for (int lane = 0; lane < 32; ++lane) {
        if (!(v.lanes >> lane & 1u)) continue;
        const size_t q = v.image + size_t(lane);
        const bool c = v.covered >> lane & 1u;
        const int k = v.slot + lane;
        ASSERT_TRUE(sameBits(img[0][q], c ? want->r[k] : 0.0f)) << q;
        ASSERT_TRUE(sameBits(img[1][q], c ? want->g[k] : 0.0f)) << q;
        ASSERT_TRUE(sameBits(img[2][q], c ? want->b[k] : ba_background)) << q;
        ASSERT_EQ(img[3][q], c ? 1.0f : ba_background) << q;
        ASSERT_EQ(img[4][q], with_count ? (c ? 7.0f : 0.0f) : -9.0f) << q;
      }
    }
    for (size_t q = 0; q < p.visibility.size(); ++q) {
      if (!p.inRect(q)) {
        for (auto& plane : img) ASSERT_EQ(plane[q], -9.0f) << q;
      }
    }
  }
  }
}

// Every tile on its own, from the plain forms: the covered pixels copied
// into the scratch, tileViewVectors, the kernel with the tile's list,
// composeTile. Background transparent black.
void tileByTile(const testing::LitScene& ls, const LightSet& lights, const LightingOptions& o,
                RgbaImage& out, Plane<float>& counts) {
  const GBuffer& gb = ls.gbuffer;
  const LightingTileGrid grid(gb.width, gb.height, o.tile_size);
  std::vector<TileDepthBounds> bounds;
  computeTileDepthBounds(gb, grid, o.isa, o.culling == CullingMode::Clusters, bounds);
  TileLightLists lists;
  buildTileLightLists(lights, ls.camera, grid, bounds, o.culling, o.isa, lists);
  const LightSoA soa = makeLightSoA(lights);
  out.reset(gb.width, gb.height);
  counts.assign(gb.pixelCount(), 0.0f);
  auto in = std::make_unique<TileShadingInput>();
  auto sums = std::make_unique<TileShadingOutput>();
  auto m = std::make_unique<TileMaterial>();
  auto colour = std::make_unique<TileColour>();
  const ShadingSettings settings;
  const float eye[3] = {ls.camera.eye.x, ls.camera.eye.y, ls.camera.eye.z};
  const float ambient[3] = {lights.ambient.x, lights.ambient.y, lights.ambient.z};
  // The coefficients per pixel, whether the G-buffer has them as planes or
  // in its material table.
  const Plane<float> shininess = gb.shininessPlane();
  const Plane3 ka = gb.ambientPlane(), kd = gb.diffusePlane(), ks = gb.specularPlane(),
               ke = gb.emissionPlane();
  for (int tile = 0; tile < grid.count(); ++tile) {
    const int x0 = (tile % grid.tiles_x) * grid.tile, y0 = (tile / grid.tiles_x) * grid.tile;
    std::vector<size_t> pixels;
    for (int y = y0; y < std::min(gb.height, y0 + grid.tile); ++y)
      for (int x = x0; x < std::min(gb.width, x0 + grid.tile); ++x)
        if (isCovered(gb.visibility[gb.index(x, y)])) pixels.push_back(gb.index(x, y));
    if (pixels.empty()) continue;
    const int n = int(pixels.size());
    const int padded = (n + kTileBlock - 1) / kTileBlock * kTileBlock;
    float* const dst[19] = {in->px,   in->py,   in->pz,   in->nx,   in->ny,   in->nz,   in->alpha,
                            m->ka_r,  m->ka_g,  m->ka_b,  m->kd_r,  m->kd_g,  m->kd_b,  m->ks_r,
                            m->ks_g,  m->ks_b,  m->ke_r,  m->ke_g,  m->ke_b};
    const float* const src[19] = {
        gb.position.x.data(), gb.position.y.data(), gb.position.z.data(), gb.normal.x.data(),
        gb.normal.y.data(),   gb.normal.z.data(),   shininess.data(),     ka.x.data(),
        ka.y.data(),          ka.z.data(),          kd.x.data(),          kd.y.data(),
        kd.z.data(),          ks.x.data(),          ks.y.data(),          ks.z.data(),
        ke.x.data(),          ke.y.data(),          ke.z.data()};
    for (int a = 0; a < 19; ++a) {
      std::fill_n(dst[a], padded, a == 5 || a == 6 ? 1.0f : 0.0f);  // inert: nz = alpha = 1
      for (int i = 0; i < n; ++i) dst[a][i] = src[a][pixels[size_t(i)]];
    }
    in->count = padded;
    tileViewVectors(o.isa, eye, *in);
    const KernelOptions ko{settings.specular, lights.ambient_mode == AmbientMode::OpenGL};
    shadeTileKernel(o.isa, ko, *in, soa, lists.begin(tile), lists.count(tile), *sums);
    composeTile(o.isa, ambient, *m, *sums, padded, *colour);
    for (int i = 0; i < n; ++i) {
      const size_t q = pixels[size_t(i)];
      out.r[q] = colour->r[i];
      out.g[q] = colour->g[i];
      out.b[q] = colour->b[i];
      out.a[q] = 1.0f;
      counts[q] = float(lists.count(tile));
    }
  }
}

// Few lights (neighbouring tiles share lists: long spans) and many (short
// spans), tile sizes that do and do not divide the band and the image.
TEST_P(TileGather, PassEqualsEveryTileShadedOnItsOwn) {
  for (int light_count : {1, 3, 40}) {
    const testing::LitScene ls =
        testing::rasterize(testing::randomLitScene(5 + uint32_t(light_count), light_count), 97, 61);
    const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
    for (int tile : {4, 7, 16, 32}) {
      for (CullingMode culling : {CullingMode::None, CullingMode::Tiles}) {
        SCOPED_TRACE("lights " + std::to_string(light_count) + " tile " + std::to_string(tile) +
                     " culling " + std::to_string(int(culling)));
        LightingOptions o;
        o.isa = GetParam();
        o.tile_size = tile;
        o.culling = culling;
        RgbaImage want, got;
        Plane<float> want_count, got_count;
        tileByTile(ls, lights, o, want, want_count);
        shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, o, got, &got_count);
        for (size_t i = 0; i < got.r.size(); ++i) {
          ASSERT_TRUE(sameBits(got.r[i], want.r[i])) << "pixel " << i;
          ASSERT_TRUE(sameBits(got.g[i], want.g[i])) << "pixel " << i;
          ASSERT_TRUE(sameBits(got.b[i], want.b[i])) << "pixel " << i;
          ASSERT_TRUE(sameBits(got.a[i], want.a[i])) << "pixel " << i;
          ASSERT_EQ(got_count[i], want_count[i]) << "pixel " << i;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isas, TileGather,
                         ::testing::Values(KernelIsa::Scalar, KernelIsa::Avx2, KernelIsa::Avx512),
                         [](const ::testing::TestParamInfo<KernelIsa>& isa) {
                           return std::string(isaName(isa.param));
                         });

}  // namespace
}  // namespace tessera
