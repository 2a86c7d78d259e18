// The SIMD lighting kernel against the exact scalar reference, and the fast
// exp2/log2/pow it uses against the C library.
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/simd.h"
#include "lighting/lighting_pass.h"
#include "lighting/shade_tile.h"
#include "lighting_fixtures.h"

namespace tessera {
namespace fast_pow_scalar {
using V = simd::Scalar;
#include "lighting/fast_pow.h"
}  // namespace fast_pow_scalar

namespace {

using fast_pow_scalar::V;

TEST(FastPow, Log2IsWithinThreeTenthsOfAMillionthPlusRounding) {
  // 3e-7 from the polynomial, plus the float rounding of a result of size |y|.
  for (double x = 1e-30; x < 1e30; x *= 1.0007) {
    const float xf = float(x);
    const double want = std::log2(double(xf));
    ASSERT_NEAR(fast_pow_scalar::fastLog2<V>(xf), want, 3e-7 + 1.2e-7 * std::abs(want)) << xf;
  }
  for (float x = 0.5f; x < 2.0f; x += 1e-5f) {
    ASSERT_NEAR(fast_pow_scalar::fastLog2<V>(x), std::log2(double(x)), 3e-7) << x;
  }
}

TEST(FastPow, Exp2IsWithinThreeTenthsOfAMillionthRelative) {
  for (float x = -125.0f; x < 127.0f; x += 0.001f) {
    const double want = std::exp2(double(x));
    ASSERT_NEAR(fast_pow_scalar::fastExp2<V>(x) / want, 1.0, 3e-7) << x;
  }
}

TEST(FastPow, PowIsWithinTenMillionthsRelativeWhereItMatters) {
  // Where x^a > 1e-3 (a visible highlight), for exponents up to 8192.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int k = 0; k < 200000; ++k) {
    const float a = std::pow(2.0f, 13.0f * u(rng));
    const float x = std::pow(1e-3f, u(rng) / a);  // x^a in [1e-3, 1]
    const double want = std::pow(double(x), double(a));
    ASSERT_NEAR(fast_pow_scalar::fastPow<V>(x, a) / want, 1.0, 1e-5) << x << "^" << a;
  }
  EXPECT_EQ(fast_pow_scalar::fastPow<V>(0.0f, 0.0f), 1.0f);  // 0^0 = 1 (SHADING.md)
  EXPECT_LT(fast_pow_scalar::fastPow<V>(0.0f, 2.0f), 1e-30f);
}

// Per channel within 1e-3 relative of the exact scalar path (with an
// absolute floor for values near zero, where relative error is meaningless).
void expectImagesClose(const RgbaImage& a, const RgbaImage& b, double rel, double abs_floor) {
  ASSERT_EQ(a.r.size(), b.r.size());
  size_t bad = 0;
  for (size_t i = 0; i < a.r.size(); ++i) {
    for (auto ch : {&RgbaImage::r, &RgbaImage::g, &RgbaImage::b}) {
      const double x = (a.*ch)[i], y = (b.*ch)[i];
      if (std::abs(x - y) > rel * std::abs(y) + abs_floor) {
        if (++bad < 5) ADD_FAILURE() << "pixel " << i << ": " << x << " vs " << y;
      }
    }
    ASSERT_EQ(a.a[i], b.a[i]);
  }
  EXPECT_EQ(bad, 0u);
  if (std::getenv("SHADE_TILE_VERBOSE")) {
    double worst = 0;
    for (size_t i = 0; i < a.r.size(); ++i)
      for (auto ch : {&RgbaImage::r, &RgbaImage::g, &RgbaImage::b})
        worst = std::max(worst, std::abs((a.*ch)[i] - (b.*ch)[i]) / (std::abs((b.*ch)[i]) + 1e-3));
    std::printf("worst relative error (floor 1e-3) %.3g\n", worst);
  }
}

// Every kernel is one test instance, skipped (not silently passed) where the
// build or the CPU lacks its instruction set.
class ShadeTileKernel : public ::testing::TestWithParam<KernelIsa> {
 protected:
  void SetUp() override {
    if (!kernelAvailable(GetParam()))
      GTEST_SKIP() << isaName(GetParam()) << " is not built or this CPU lacks it";
  }
};

std::string isaLabel(const ::testing::TestParamInfo<KernelIsa>& i) { return std::string(isaName(i.param)); }

// The SIMD kernel against the exact scalar path on the same G-buffer. The
// kernel's powers are within 1e-5 relative (fast_pow.h); its bases come
// from reciprocal square roots with one Newton step and fused products,
// within a few ulp of the scalar ones, and a power alpha multiplies a base's
// relative error by alpha. Phong: r.v within ~1.2e-7, alpha <= 201 here:
// 2.4e-5 + 1e-5, so 5e-5. Blinn-Phong: n.h divides by |l + v| =
// sqrt(2 + 2 l.v), which loses digits as l approaches -v, ~5e-7, and the
// exponent is 4 x 201: 4e-4 + 1e-5, so 5e-4. The floor 1e-6 covers sums
// near zero. (Was 1e-3 relative and 1e-5 absolute for both.)
TEST_P(ShadeTileKernel, MatchesTheExactScalarPath) {
  const KernelIsa isa = GetParam();
  for (SpecularModel spec : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
    for (AmbientMode ambient : {AmbientMode::Seed, AmbientMode::OpenGL}) {
      const testing::LitScene ls = testing::rasterize(testing::randomLitScene(11, 120), 200, 120);
      const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, ambient);
      ShadingSettings settings;
      settings.specular = spec;
      LightingOptions reference;
      reference.path = LightingPath::Reference;
      RgbaImage want;
      shadeGBuffer(ls.gbuffer, ls.camera, lights, settings, reference, want);
      SCOPED_TRACE(std::string(isaName(isa)) + (spec == SpecularModel::Phong ? " phong" : " blinn") +
                   (ambient == AmbientMode::Seed ? " seed" : " gl"));
      LightingOptions fast;
      fast.isa = isa;
      RgbaImage got;
      shadeGBuffer(ls.gbuffer, ls.camera, lights, settings, fast, got);
      expectImagesClose(got, want, spec == SpecularModel::Phong ? 5e-5 : 5e-4, 1e-6);
    }
  }
}

TEST(ShadeTile, PartialTilesAtTheImageEdgeAreShaded) {
  // 37 x 23 leaves partial tiles on two sides and pads the last vectors.
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(5, 20), 37, 23);
  const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, AmbientMode::Seed);
  LightingOptions reference;
  reference.path = LightingPath::Reference;
  RgbaImage want, got;
  shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, reference, want);
  shadeGBuffer(ls.gbuffer, ls.camera, lights, ShadingSettings{}, LightingOptions{}, got);
  expectImagesClose(got, want, 1e-3, 1e-5);
}

// The gather's helpers against their definitions, for every kernel built:
// the view vector normalize(eye - p) and ke + ka (La + A) + kd D + ks S.
TEST_P(ShadeTileKernel, ViewVectorsAndCompositionMatchTheirFormulas) {
  std::mt19937 rng(21u);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f), c(0.0f, 2.0f);
  static TileShadingInput in;
  static TileShadingOutput sums;
  static TileMaterial m;
  static TileColour colour;
  in.count = kMaxTilePixels;
  for (int i = 0; i < kMaxTilePixels; ++i) {
    in.px[i] = u(rng), in.py[i] = u(rng), in.pz[i] = u(rng);
    float* fields[] = {&sums.d_r[i], &sums.d_g[i], &sums.d_b[i], &sums.s_r[i], &sums.s_g[i],
                       &sums.s_b[i], &sums.a_r[i], &sums.a_g[i], &sums.a_b[i], &m.ka_r[i],
                       &m.ka_g[i], &m.ka_b[i], &m.kd_r[i], &m.kd_g[i], &m.kd_b[i], &m.ks_r[i],
                       &m.ks_g[i], &m.ks_b[i], &m.ke_r[i], &m.ke_g[i], &m.ke_b[i]};
    for (float* f : fields) *f = c(rng);
  }
  const float eye[3] = {3.0f, -7.0f, 120.0f}, ambient[3] = {0.1f, 0.2f, 0.3f};
  {
    const KernelIsa isa = GetParam();
    tileViewVectors(isa, eye, in);
    composeTile(isa, ambient, m, sums, in.count, colour);
    for (int i = 0; i < kMaxTilePixels; ++i) {
      const glm::dvec3 d = glm::normalize(glm::dvec3(eye[0] - double(in.px[i]),
                                                     eye[1] - double(in.py[i]),
                                                     eye[2] - double(in.pz[i])));
      ASSERT_NEAR(in.vx[i], d.x, 1e-6) << isaName(isa) << " pixel " << i;
      ASSERT_NEAR(in.vy[i], d.y, 1e-6) << isaName(isa) << " pixel " << i;
      ASSERT_NEAR(in.vz[i], d.z, 1e-6) << isaName(isa) << " pixel " << i;
      const double want[3] = {
          double(m.ke_r[i]) + double(m.ka_r[i]) * (ambient[0] + double(sums.a_r[i])) +
              double(m.kd_r[i]) * sums.d_r[i] + double(m.ks_r[i]) * sums.s_r[i],
          double(m.ke_g[i]) + double(m.ka_g[i]) * (ambient[1] + double(sums.a_g[i])) +
              double(m.kd_g[i]) * sums.d_g[i] + double(m.ks_g[i]) * sums.s_g[i],
          double(m.ke_b[i]) + double(m.ka_b[i]) * (ambient[2] + double(sums.a_b[i])) +
              double(m.kd_b[i]) * sums.d_b[i] + double(m.ks_b[i]) * sums.s_b[i]};
      const float got[3] = {colour.r[i], colour.g[i], colour.b[i]};
      for (int ch = 0; ch < 3; ++ch)
        ASSERT_NEAR(got[ch], want[ch], 1e-6 * want[ch] + 1e-7) << isaName(isa) << " pixel " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, ShadeTileKernel,
                         ::testing::Values(KernelIsa::Scalar, KernelIsa::Avx2, KernelIsa::Avx512),
                         isaLabel);

}  // namespace
}  // namespace tessera
