// Toon lighting in the SIMD kernel (KernelOptions::toon) against its exact
// scalar reference, shadePointToon (LightingPath::Reference), for every
// kernel built, both speculars and both ambient modes, several band counts.
//
// The kernel's factors come from fast pow and reciprocal square roots
// (relative error ~1e-5), so a factor within that distance of a band edge
// or of the specular threshold may land on the other side: such a pixel
// differs by a whole band. Those pixels must be rare (at most 0.1% of the
// covered ones here, where ~100 lights overlap; 0 or 1 of 17,813 measured);
// every other pixel matches to the kernel's stated 1e-3 relative tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lighting/lighting_pass.h"
#include "lighting_fixtures.h"

namespace tessera {
namespace {

struct Mismatch {
  size_t pixels = 0, covered = 0;
};

Mismatch compare(const RgbaImage& got, const RgbaImage& want) {
  Mismatch m;
  for (size_t i = 0; i < want.r.size(); ++i) {
    if (want.a[i] == 0.0f) continue;
    ++m.covered;
    bool differs = false;
    for (auto ch : {&RgbaImage::r, &RgbaImage::g, &RgbaImage::b}) {
      const double x = (got.*ch)[i], y = (want.*ch)[i];
      differs = differs || std::abs(x - y) > 1e-3 * std::abs(y) + 1e-5;
    }
    m.pixels += differs;
  }
  return m;
}

TEST(ToonKernel, EveryKernelMatchesTheScalarToonReference) {
  const testing::LitScene ls = testing::rasterize(testing::randomLitScene(23, 100), 200, 120);
  for (KernelIsa isa : {KernelIsa::Scalar, KernelIsa::Avx2, KernelIsa::Avx512}) {
    if (!kernelAvailable(isa)) GTEST_SKIP() << isaName(isa) << " kernel not in this build or CPU";
  }
  for (SpecularModel spec : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
    for (AmbientMode ambient : {AmbientMode::Seed, AmbientMode::OpenGL}) {
      for (int bands : {1, 3, 4, 8}) {
        const LightSet lights = prepareLights(ls.scene.lights, ls.scene.ambient, ambient);
        ShadingSettings settings;
        settings.specular = spec;
        settings.toon.bands = bands;
        settings.toon.specular_threshold = bands == 3 ? 0.25f : 0.5f;
        LightingOptions reference;
        reference.path = LightingPath::Reference;
        LightingPass exact;
        exact.prepare(ls.gbuffer, ls.camera, lights, reference);
        RgbaImage want, phong;
        exact.shade(settings, true, want);
        exact.shade(settings, false, phong);
        // The reference is really quantized: most pixels are not Phong's.
        const Mismatch toon_vs_phong = compare(phong, want);
        ASSERT_GT(toon_vs_phong.pixels, toon_vs_phong.covered / 2);
        for (KernelIsa isa : {KernelIsa::Scalar, KernelIsa::Avx2, KernelIsa::Avx512}) {
          const std::string what = std::string(isaName(isa)) +
                                   (spec == SpecularModel::Phong ? " phong" : " blinn") +
                                   (ambient == AmbientMode::Seed ? " seed" : " gl") + " bands " +
                                   std::to_string(bands);
          LightingOptions fast;
          fast.isa = isa;
          LightingPass pass;
          pass.prepare(ls.gbuffer, ls.camera, lights, fast);
          RgbaImage got;
          pass.shade(settings, true, got);
          const Mismatch m = compare(got, want);
          ASSERT_GT(m.covered, 10000u) << what;
          EXPECT_LE(m.pixels, m.covered / 1000) << what << ": " << m.pixels << " of "
                                                     << m.covered << " covered pixels differ";
        }
      }
    }
  }
}

}  // namespace
}  // namespace tessera
