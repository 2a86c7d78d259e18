// The shading step's memory moves (lighting/tile_rows.h) against plain
// copies, and the banded SIMD pass (lighting/lighting_pass.cpp: bands of
// rows touched in memory order, tiles shaded band by band, the image written
// with streaming stores) against the exact scalar path, for tile sizes that
// do and do not divide the band, odd image sizes and any thread count.
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "lighting/lighting_pass.h"
#include "lighting/tile_rows.h"
#include "lighting_fixtures.h"

namespace tessera {
namespace {

// Every destination alignment within a line and every length up to four
// lines and a bit: the values in range equal the source, the floats around
// it are untouched.
TEST(TileRows, StreamingRowStoreEqualsAPlainCopy) {
  constexpr int kMax = 4 * kLineFloats + 7;
  alignas(64) float src[kMax + kLineFloats];
  for (int i = 0; i < kMax + kLineFloats; ++i) src[i] = float(i) * 0.25f - 3.0f;
  for (int shift = 0; shift < kLineFloats; ++shift) {
    for (int length = 0; length <= kMax; ++length) {
      alignas(64) float got[kMax + 3 * kLineFloats], want[kMax + 3 * kLineFloats];
      std::fill(std::begin(got), std::end(got), -7.0f);
      std::fill(std::begin(want), std::end(want), -7.0f);
      float* const dst = got + kLineFloats + shift;
      storeRowStreaming(dst, src + shift, length);
      streamFence();
      std::memcpy(want + kLineFloats + shift, src + shift, size_t(length) * sizeof(float));
      for (size_t i = 0; i < std::size(got); ++i)
        ASSERT_EQ(got[i], want[i]) << "shift " << shift << " length " << length << " at " << i;
    }
  }
}

// Relative closeness as in test_shade_tile.cpp: the fast powers and the
// reciprocal square roots keep the SIMD image within 1e-3 of the exact one.
void expectClose(const RgbaImage& got, const RgbaImage& want) {
  ASSERT_EQ(got.r.size(), want.r.size());
  size_t bad = 0;
  for (size_t i = 0; i < got.r.size(); ++i) {
    for (auto ch : {&RgbaImage::r, &RgbaImage::g, &RgbaImage::b}) {
      const double x = (got.*ch)[i], y = (want.*ch)[i];
      if (!(std::abs(x - y) <= 1e-3 * std::abs(y) + 1e-5) && ++bad < 5)
        ADD_FAILURE() << "pixel " << i << ": " << x << " vs " << y;
    }
    ASSERT_EQ(got.a[i], want.a[i]) << "pixel " << i;
  }
  EXPECT_EQ(bad, 0u);
}

// Every tile size the options allow the shape of (4..32, some not
// multiples of the 4-row band, some not dividing the image), on an image
// whose sides are not multiples of any of them: the same image as the
// exact path, background exactly transparent black, and the same light
// counts, with and without the light-count plane.
TEST(LightingBands, BandedPassMatchesTheExactPathAtEveryTileSize) {
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(23, 40), 83, 45);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  size_t background = 0;
  for (uint32_t v : ls.gbuffer.visibility) background += isCovered(v) ? 0 : 1;
  ASSERT_GT(background, 0u);  // the picture has background to clear
  for (int tile : {4, 5, 7, 8, 13, 16, 24, 32}) {
    SCOPED_TRACE("tile " + std::to_string(tile));
    LightingOptions fast, exact;
    fast.tile_size = exact.tile_size = tile;
    exact.path = LightingPath::Reference;
    RgbaImage want, got, got_without_count;
    Plane<float> want_count, got_count;
    shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, exact, want, &want_count);
    shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, fast, got, &got_count);
    shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, fast, got_without_count);
    expectClose(got, want);
    for (size_t i = 0; i < got.r.size(); ++i) {
      ASSERT_EQ(got_count[i], want_count[i]) << "pixel " << i;
      ASSERT_EQ(got.r[i], got_without_count.r[i]) << "pixel " << i;
      if (!isCovered(ls.gbuffer.visibility[i])) {
        ASSERT_EQ(got.r[i], 0.0f);
        ASSERT_EQ(got.g[i], 0.0f);
        ASSERT_EQ(got.b[i], 0.0f);
        ASSERT_EQ(got.a[i], 0.0f);
      }
    }
  }
}

// The pass splits the image into rows of tiles across threads: one thread
// and two give the same bits (run under TSan too: .ci/sanitizers).
TEST(LightingBands, ImageIsBitIdenticalForAnyThreadCount) {
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(31, 60), 160, 96);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  RgbaImage images[2];
  Plane<float> counts[2];
  for (int k = 0; k < 2; ++k) {
    tbb::task_arena arena(k + 1);
    arena.execute([&] {
      shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, LightingOptions{},
                   images[k], &counts[k]);
    });
  }
  for (size_t i = 0; i < images[0].r.size(); ++i) {
    ASSERT_EQ(std::memcmp(&images[0].r[i], &images[1].r[i], sizeof(float)), 0) << i;
    ASSERT_EQ(std::memcmp(&images[0].g[i], &images[1].g[i], sizeof(float)), 0) << i;
    ASSERT_EQ(std::memcmp(&images[0].b[i], &images[1].b[i], sizeof(float)), 0) << i;
    ASSERT_EQ(images[0].a[i], images[1].a[i]) << i;
    ASSERT_EQ(counts[0][i], counts[1][i]) << i;
  }
}

}  // namespace
}  // namespace tessera
