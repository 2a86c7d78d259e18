// Tile depth bounds (lighting/tile_bounds.h): the SIMD column kernels of
// every instruction set equal the scalar tile-by-tile reference bit for bit,
// and the reference has the properties culling relies on.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "lighting/tile_bounds.h"

namespace tessera {
namespace {

// Coverage and depths with what real frames have (empty tiles, partly
// covered tiles, tiles at one depth) and what they should not but might
// (infinite and NaN depths on covered pixels).
GBuffer randomBounds(uint32_t seed, int w, int h) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> depth(0.1f, 100.0f), unit(0.0f, 1.0f);
  GBuffer gb;
  gb.allocate(w, h, false);
  const float flat = depth(rng);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = gb.index(x, y);
      // Regions by position, so whole tiles come out empty or flat.
      const int region = (x / 11 + 3 * (y / 9)) % 5;
      const float u = unit(rng);
      if (region == 0 || u < 0.2f) continue;  // uncovered: visibility kNoPrimitive
      gb.visibility[p] = uint32_t(p) & kPrimitiveMask;
      float z = region == 1 ? flat : depth(rng);
      if (u > 0.998f) z = std::numeric_limits<float>::infinity();
      if (u > 0.996f && u <= 0.998f) z = std::numeric_limits<float>::quiet_NaN();
      gb.view_depth[p] = z;
    }
  }
  return gb;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectSame(const TileDepthBounds& a, const TileDepthBounds& b, const char* what, int tile) {
  EXPECT_TRUE(sameBits(a.z_min, b.z_min))
      << what << " tile " << tile << ": " << a.z_min << " vs " << b.z_min;
  EXPECT_TRUE(sameBits(a.z_max, b.z_max))
      << what << " tile " << tile << ": " << a.z_max << " vs " << b.z_max;
  EXPECT_TRUE(sameBits(a.slice_scale, b.slice_scale)) << what << " tile " << tile;
  EXPECT_EQ(a.slice_mask, b.slice_mask) << what << " tile " << tile;
}

struct Shape {
  int width, height, tile;
};
constexpr Shape kShapes[] = {{1, 1, 16}, {7, 5, 4}, {33, 17, 16}, {100, 64, 7},
                             {255, 40, 32}, {130, 70, 16}, {64, 33, 8}};

// Each kernel is one test instance, skipped where it is not available.
class TileBoundsKernel : public ::testing::TestWithParam<KernelIsa> {};

TEST_P(TileBoundsKernel, EqualsTheScalarReferenceBitForBit) {
  const KernelIsa isa = GetParam();
  if (!kernelAvailable(isa)) GTEST_SKIP() << isaName(isa) << " is not built or this CPU lacks it";
  uint32_t seed = 1;
  for (const Shape& s : kShapes) {
    const GBuffer gb = randomBounds(seed++, s.width, s.height);
    const LightingTileGrid grid(s.width, s.height, s.tile);
    const std::vector<TileDepthBounds> want = computeTileDepthBoundsReference(gb, grid);
    {
      SCOPED_TRACE(testing::Message() << isaName(isa) << " " << s.width << "x" << s.height
                                      << " tile " << s.tile);
      const auto got = computeTileDepthBounds(gb, grid, isa, true);
      ASSERT_EQ(got.size(), want.size());
      for (size_t t = 0; t < want.size(); ++t) expectSame(got[t], want[t], "with slices", int(t));

      // Without slice masks: the same ranges, and every slice possible.
      const auto ranges = computeTileDepthBounds(gb, grid, isa, false);
      for (size_t t = 0; t < want.size(); ++t) {
        TileDepthBounds w = want[t];
        w.slice_mask = w.empty() ? 0u : ~0u;
        expectSame(ranges[t], w, "without slices", int(t));
      }
    }
  }
}

// What light culling relies on, checked pixel by pixel through the public
// interval test a light's depth range also goes through.
TEST(TileDepthBounds, ReferenceBoundsEveryCoveredPixelAndNothingElse) {
  const GBuffer gb = randomBounds(99, 130, 70);
  const LightingTileGrid grid(130, 70, 16);
  const auto bounds = computeTileDepthBoundsReference(gb, grid);
  for (int ty = 0; ty < grid.tiles_y; ++ty) {
    for (int tx = 0; tx < grid.tiles_x; ++tx) {
      const TileDepthBounds& b = bounds[size_t(ty * grid.tiles_x + tx)];
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      uint32_t seen = 0;
      bool any = false;
      for (int y = ty * 16; y < std::min(70, ty * 16 + 16); ++y) {
        for (int x = tx * 16; x < std::min(130, tx * 16 + 16); ++x) {
          const size_t p = gb.index(x, y);
          const float z = gb.view_depth[p];
          if (!isCovered(gb.visibility[p]) || std::isnan(z)) continue;
          any = true;
          lo = std::min(lo, z);
          hi = std::max(hi, z);
          const uint32_t slice = b.sliceMask(z, z);
          EXPECT_NE(slice & b.slice_mask, 0u) << "pixel " << x << "," << y << " at " << z;
          seen |= slice;
        }
      }
      EXPECT_EQ(b.empty(), !any);
      if (!any) continue;
      EXPECT_EQ(b.z_min, lo);
      EXPECT_EQ(b.z_max, hi);
      // Every occupied slice is some pixel's (single-slice intervals only:
      // a degenerate or infinite range answers all slices for any interval).
      if (b.z_max > b.z_min && std::isfinite(b.z_max)) {
        EXPECT_EQ(b.slice_mask, seen);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, TileBoundsKernel,
                         ::testing::Values(KernelIsa::Scalar, KernelIsa::Avx2, KernelIsa::Avx512),
                         [](const ::testing::TestParamInfo<KernelIsa>& i) {
                           return std::string(isaName(i.param));
                         });

}  // namespace
}  // namespace tessera
