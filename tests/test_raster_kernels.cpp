// The SIMD tile walks (gbuffer/raster_kernel.h) against the per-pixel
// reference walk: the same depth and visibility bits and the same fragment
// counts, for random triangles of every size, both orientations, image and
// tile sizes that are not multiples of the block, and coordinates at the
// guard band.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/gbuffer.h>
#include "gbuffer/limits.h"
#include "gbuffer/raster_kernel.h"
#include "gbuffer/raster_tile.h"
#include "gbuffer/setup.h"
#include "lighting/kernel_isa.h"

namespace tessera {
namespace {

using raster::RasterIsa;
using raster::SetupResult;
using raster::TileRect;
using raster::TriangleSetup;


// Random clip-space triangles (w = 1) of a mix of sizes; `reach` scales how
// far outside the image vertices may go, in image sizes.
std::vector<TriangleSetup> randomSetups(int w, int h, int count, double reach, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<TriangleSetup> setups;
  while (int(setups.size()) < count) {
    const int kind = int(rng() % 4);
    double cx = (u(rng) * (1 + 2 * reach) - reach) * w, cy = (u(rng) * (1 + 2 * reach) - reach) * h;
    const double size = kind == 0 ? 0.5 + 3 * u(rng)           // tiny
                        : kind == 1 ? 2 + 30 * u(rng)            // small
                        : kind == 2 ? 20 + 0.8 * w * u(rng)      // large
                                    : (1 + 2 * reach) * w * u(rng);  // huge
    Vec4 v[3];
    for (int k = 0; k < 3; ++k) {
      double px = cx + size * (u(rng) - 0.5), py = cy + size * (u(rng) - 0.5);
      if (rng() % 8 == 0) {  // on a pixel centre or half-pixel grid line
        px = std::floor(px) + 0.5 * double(rng() % 2);
        py = std::floor(py) + 0.5;
      }
      const float z = float(0.2 + 0.6 * u(rng));
      v[k] = Vec4(float(2.0 * px / w - 1.0), float(1.0 - 2.0 * py / h), z, 1.0f);
    }
    TriangleSetup s;
    if (raster::setupTriangle(v, w, h, false, uint32_t(setups.size()), s) == SetupResult::Ok) {
      setups.push_back(s);
    }
  }
  return setups;
}

struct Target {
  std::vector<float> depth;
  std::vector<uint32_t> visibility;
  uint64_t fragments = 0;
  Target(int w, int h) : depth(size_t(w) * h, -1.0f), visibility(size_t(w) * h, kNoPrimitive) {}
};

// Draws every setup over a tiling of the image with the given walk.
Target draw(RasterIsa isa, const std::vector<TriangleSetup>& setups, int w, int h, int tile) {
  Target t(w, h);
  std::vector<uint32_t> entries(setups.size());
  for (size_t i = 0; i < entries.size(); ++i) entries[i] = uint32_t(i);
  for (int y0 = 0; y0 < h; y0 += tile) {
    for (int x0 = 0; x0 < w; x0 += tile) {
      const TileRect rect{x0, y0, std::min(w, x0 + tile), std::min(h, y0 + tile)};
      t.fragments += raster::rasterTrianglesKernel(isa, setups.data(), entries.data(),
                                                   entries.size(), rect, t.depth.data(),
                                                   t.visibility.data(), w);
    }
  }
  return t;
}

void expectSameAsReference(RasterIsa isa, const std::vector<TriangleSetup>& setups, int w, int h,
                           int tile) {
  const Target ref = draw(RasterIsa::Reference, setups, w, h, tile);
  {
    const Target got = draw(isa, setups, w, h, tile);
    const std::string what = std::string(raster::rasterIsaName(isa)) + " image " +
                             std::to_string(w) + "x" + std::to_string(h) + " tile " +
                             std::to_string(tile);
    EXPECT_EQ(got.fragments, ref.fragments) << what;
    size_t first_diff = ref.depth.size();
    for (size_t i = 0; i < ref.depth.size(); ++i) {
      if (std::memcmp(&got.depth[i], &ref.depth[i], 4) != 0 ||
          got.visibility[i] != ref.visibility[i]) {
        first_diff = i;
        break;
      }
    }
    EXPECT_EQ(first_diff, ref.depth.size())
        << what << ": first different pixel (" << first_diff % w << ", " << first_diff / w
        << "): visibility " << got.visibility[std::min(first_diff, ref.depth.size() - 1)]
        << " vs reference " << ref.visibility[std::min(first_diff, ref.depth.size() - 1)];
  }
}

// Which kernels this CPU runs, asked of the compiler's own CPUID check
// (not the library's): each of those must be built and available, the
// others not, and the widest must be the one chosen. Was
// EveryKernelIsBuiltAndTheBestOneIsAvailable, which held whatever was built.
TEST(RasterKernels, EveryKernelThisCpuRunsIsBuiltAndTheWidestIsChosen) {
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = __builtin_cpu_supports("avx512f");
#else
  const bool avx2 = false, avx512 = false;
#endif
  EXPECT_TRUE(raster::rasterIsaAvailable(RasterIsa::Reference));
  EXPECT_TRUE(raster::rasterIsaAvailable(RasterIsa::Scalar));
  EXPECT_EQ(raster::rasterIsaAvailable(RasterIsa::Avx2), avx2);
  EXPECT_EQ(raster::rasterIsaAvailable(RasterIsa::Avx512), avx512);
  EXPECT_EQ(raster::bestRasterIsa(),
            avx512 ? RasterIsa::Avx512 : avx2 ? RasterIsa::Avx2 : RasterIsa::Scalar);
  // The lighting and culling kernels (lighting/kernel_isa.h) likewise.
  EXPECT_TRUE(kernelAvailable(KernelIsa::Scalar));
  EXPECT_EQ(kernelAvailable(KernelIsa::Avx2), avx2);
  EXPECT_EQ(kernelAvailable(KernelIsa::Avx512), avx512);
}

// Each walk is one test instance, skipped where it is not available.
class RasterKernel : public ::testing::TestWithParam<RasterIsa> {
 protected:
  void SetUp() override {
    if (!raster::rasterIsaAvailable(GetParam()))
      GTEST_SKIP() << raster::rasterIsaName(GetParam()) << " is not built or this CPU lacks it";
  }
};

TEST_P(RasterKernel, MatchReferenceBitForBitOnRandomTriangles) {
  const std::vector<TriangleSetup> setups = randomSetups(160, 96, 3000, 0.3, 42u);
  for (int tile : {16, 64, 128}) expectSameAsReference(GetParam(), setups, 160, 96, tile);
}

TEST_P(RasterKernel, MatchReferenceOnOddImageAndTileSizes) {
  const std::vector<TriangleSetup> setups = randomSetups(67, 45, 2000, 0.5, 7u);
  for (int tile : {8, 13, 37, 1024}) expectSameAsReference(GetParam(), setups, 67, 45, tile);
}

TEST_P(RasterKernel, MatchReferenceWithVerticesAtTheGuardBand) {
  // A 64x64 image with vertices up to the +-16384 px guard band: edge deltas
  // near 2^23 sub-pixels, the int32 lanes' worst case.
  constexpr int kW = 64, kH = 64;
  std::mt19937 rng(99u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double g = double(raster::kGuardBandPixels);
  std::vector<TriangleSetup> setups;
  while (setups.size() < 400) {
    Vec4 v[3];
    for (int k = 0; k < 3; ++k) {
      // One vertex near the image, the others far out at the band.
      const double px = k == 0 ? kW * (0.5 + u(rng)) : kW / 2.0 + g * u(rng);
      const double py = k == 0 ? kH * (0.5 + u(rng)) : kH / 2.0 + g * u(rng);
      v[k] = Vec4(float(2.0 * px / kW - 1.0), float(1.0 - 2.0 * py / kH),
                  float(0.3 + 0.2 * u(rng)), 1.0f);
    }
    TriangleSetup s;
    if (raster::setupTriangle(v, kW, kH, false, uint32_t(setups.size()), s) == SetupResult::Ok) {
      setups.push_back(s);
    }
  }
  for (int tile : {16, 64}) expectSameAsReference(GetParam(), setups, kW, kH, tile);
}

TEST_P(RasterKernel, TrivialBlocksAndSliversMatchReference) {
  // Full-image quads (every block trivially covered) and long slivers.
  constexpr int kW = 96, kH = 80;
  std::vector<TriangleSetup> setups;
  auto add = [&](double x0, double y0, double x1, double y1, double x2, double y2, float z) {
    const Vec4 v[3] = {Vec4(float(2 * x0 / kW - 1), float(1 - 2 * y0 / kH), z, 1),
                       Vec4(float(2 * x1 / kW - 1), float(1 - 2 * y1 / kH), z, 1),
                       Vec4(float(2 * x2 / kW - 1), float(1 - 2 * y2 / kH), z, 1)};
    TriangleSetup s;
    if (raster::setupTriangle(v, kW, kH, false, uint32_t(setups.size()), s) == SetupResult::Ok) {
      setups.push_back(s);
    }
  };
  add(-10, -10, 200, -10, -10, 200, 0.5f);
  add(0, 0, 96, 0, 0, 80, 0.6f);
  add(96, 0, 96, 80, 0, 80, 0.4f);
  for (int i = 0; i < 50; ++i) add(0.3 * i, 0, 95.7 - 0.1 * i, 79.9, 0.3 * i + 0.01, 0.02, 0.7f);
  for (int tile : {16, 32, 64}) expectSameAsReference(GetParam(), setups, kW, kH, tile);
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, RasterKernel,
                         ::testing::Values(RasterIsa::Scalar, RasterIsa::Avx2, RasterIsa::Avx512),
                         [](const ::testing::TestParamInfo<RasterIsa>& i) {
                           return std::string(raster::rasterIsaName(i.param));
                         });

}  // namespace
}  // namespace tessera
