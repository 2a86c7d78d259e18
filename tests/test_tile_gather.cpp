// The shading step reading the G-buffer where it lies (lighting/shade_tile.h:
// gatherTileInputs, composeTileRuns) and shading spans of tiles that share a
// light list (lighting/lighting_pass.cpp), against the plain forms they
// replace: the planes copied element by element into the scratch, then
// tileViewVectors and composeTile; and every tile shaded on its own from
// those. The results must be the same bits, in every instruction set.
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "lighting/lighting_pass.h"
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

// Random planes of a width x height image, and runs of a tile-shaped span
// of it: some rows whole, some in pieces, some empty, at odd offsets.
struct Planes {
  int width = 53, height = 9;
  std::vector<float> data[19];  // position, normal, shininess, ka, kd, ks, ke
  TilePlanes view{};
  std::vector<TileRun> runs;
  int n = 0;

  explicit Planes(uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f);
    for (auto& d : data) {
      d.resize(size_t(width * height));
      for (float& v : d) v = u(rng);
    }
    for (float& v : data[6]) v = std::abs(v) * 40.0f;  // shininess
    for (int c = 0; c < 3; ++c) {
      view.position[c] = data[c].data();
      view.normal[c] = data[3 + c].data();
      view.ka[c] = data[7 + c].data();
      view.kd[c] = data[10 + c].data();
      view.ks[c] = data[13 + c].data();
      view.ke[c] = data[16 + c].data();
    }
    view.shininess = data[6].data();
    // A span of x in [3, 3 + 37) over all rows; runs of random coverage.
    std::bernoulli_distribution covered(0.8);
    for (int y = 0; y < height; ++y) {
      const bool whole = y % 3 == 0;
      for (int x = 3; x < 40;) {
        if (!whole && !covered(rng)) {
          ++x;
          continue;
        }
        int end = x + 1;
        while (end < 40 && (whole || covered(rng))) ++end;
        runs.push_back(TileRun{size_t(y * width + x), n, end - x});
        n += end - x;
        x = end;
      }
    }
  }
};

// What gatherTileInputs replaces: the planes copied pixel by pixel, the
// inert padding, and tileViewVectors (or the constant view vector).
void plainGather(const Planes& p, float alpha_scale, const float* eye, const float view[3],
                 KernelIsa isa, TileShadingInput& in) {
  for (const TileRun& r : p.runs) {
    for (int i = 0; i < r.length; ++i) {
      const size_t q = r.image + size_t(i);
      const int k = r.slot + i;
      in.px[k] = p.view.position[0][q];
      in.py[k] = p.view.position[1][q];
      in.pz[k] = p.view.position[2][q];
      in.nx[k] = p.view.normal[0][q];
      in.ny[k] = p.view.normal[1][q];
      in.nz[k] = p.view.normal[2][q];
      in.alpha[k] = alpha_scale * p.view.shininess[q];
    }
  }
  const int padded = (p.n + kTileBlock - 1) / kTileBlock * kTileBlock;
  for (int i = p.n; i < padded; ++i) {
    in.px[i] = in.py[i] = in.pz[i] = in.nx[i] = in.ny[i] = 0.0f;
    in.nz[i] = in.alpha[i] = 1.0f;
  }
  in.count = padded;
  if (eye) {
    tileViewVectors(isa, eye, in);
  } else {
    std::fill_n(in.vx, padded, view[0]);
    std::fill_n(in.vy, padded, view[1]);
    std::fill_n(in.vz, padded, view[2]);
  }
}

TEST_P(TileGather, GatherEqualsPlainCopiesAndViewVectors) {
  const KernelIsa isa = GetParam();
  for (uint32_t seed : {1u, 2u, 3u}) {
    const Planes p(seed);
    ASSERT_GT(p.n, 0);
    ASSERT_LE(p.n, kMaxTilePixels);
    const float eye[3] = {0.3f, -0.7f, 5.0f}, view[3] = {0.0f, 0.6f, 0.8f};
    for (bool ortho : {false, true}) {
      for (float alpha_scale : {1.0f, 4.0f}) {
        auto want = std::make_unique<TileShadingInput>();
        auto got = std::make_unique<TileShadingInput>();
        plainGather(p, alpha_scale, ortho ? nullptr : eye, view, isa, *want);
        gatherTileInputs(isa, p.view, p.runs.data(), int(p.runs.size()), p.n, alpha_scale,
                         ortho ? nullptr : eye, view, *got);
        ASSERT_EQ(got->count, want->count);
        for (int i = 0; i < want->count; ++i) {
          const float* const w[] = {want->px, want->py, want->pz, want->nx, want->ny,
                                    want->nz, want->vx, want->vy, want->vz, want->alpha};
          const float* const g[] = {got->px, got->py, got->pz, got->nx, got->ny,
                                    got->nz, got->vx, got->vy, got->vz, got->alpha};
          for (int a = 0; a < 10; ++a)
            ASSERT_TRUE(sameBits(g[a][i], w[a][i]))
                << "array " << a << " slot " << i << ": " << g[a][i] << " vs " << w[a][i];
        }
      }
    }
  }
}

TEST_P(TileGather, ComposeRunsEqualsComposeOfGatheredMaterials) {
  const KernelIsa isa = GetParam();
  const Planes p(7);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  auto sums = std::make_unique<TileShadingOutput>();
  auto m = std::make_unique<TileMaterial>();
  const int padded = (p.n + kTileBlock - 1) / kTileBlock * kTileBlock;
  for (float* a : {sums->d_r, sums->d_g, sums->d_b, sums->s_r, sums->s_g, sums->s_b, sums->a_r,
                   sums->a_g, sums->a_b})
    for (int i = 0; i < padded; ++i) a[i] = u(rng);
  float* const mats[12] = {m->ka_r, m->ka_g, m->ka_b, m->kd_r, m->kd_g, m->kd_b,
                           m->ks_r, m->ks_g, m->ks_b, m->ke_r, m->ke_g, m->ke_b};
  const float* const planes[12] = {p.view.ka[0], p.view.ka[1], p.view.ka[2], p.view.kd[0],
                                   p.view.kd[1], p.view.kd[2], p.view.ks[0], p.view.ks[1],
                                   p.view.ks[2], p.view.ke[0], p.view.ke[1], p.view.ke[2]};
  for (int c = 0; c < 12; ++c) {
    std::fill_n(mats[c], padded, 0.0f);
    for (const TileRun& r : p.runs)
      for (int i = 0; i < r.length; ++i) mats[c][r.slot + i] = planes[c][r.image + size_t(i)];
  }
  const float ambient[3] = {0.05f, 0.1f, 0.2f};
  auto want = std::make_unique<TileColour>();
  auto got = std::make_unique<TileColour>();
  composeTile(isa, ambient, *m, *sums, padded, *want);
  composeTileRuns(isa, ambient, p.view, p.runs.data(), int(p.runs.size()), *sums, *got);
  for (const TileRun& r : p.runs) {
    for (int i = r.slot; i < r.slot + r.length; ++i) {
      ASSERT_TRUE(sameBits(got->r[i], want->r[i])) << i;
      ASSERT_TRUE(sameBits(got->g[i], want->g[i])) << i;
      ASSERT_TRUE(sameBits(got->b[i], want->b[i])) << i;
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
        gb.normal.y.data(),   gb.normal.z.data(),   gb.shininess.data(),  gb.ka.x.data(),
        gb.ka.y.data(),       gb.ka.z.data(),       gb.kd.x.data(),       gb.kd.y.data(),
        gb.kd.z.data(),       gb.ks.x.data(),       gb.ks.y.data(),       gb.ks.z.data(),
        gb.ke.x.data(),       gb.ke.y.data(),       gb.ke.z.data()};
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
                         [](const ::testing::TestParamInfo<KernelIsa>& info) {
                           return std::string(isaName(info.param));
                         });

}  // namespace
}  // namespace tessera
