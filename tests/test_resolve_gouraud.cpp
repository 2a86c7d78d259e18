// The SIMD resolve kernel with Gouraud colours (gbuffer/resolve_kernel.h):
// asking for the Gouraud variant keeps the kernel on, and it writes the
// scalar resolve's bits in every plane, the three colour planes included.
#include <gtest/gtest.h>

#include <cstring>

#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "gbuffer/resolve.h"
#include "random_triangles.h"

namespace tessera {
namespace {

template <class T>
bool sameBits(const Plane<T>& a, const Plane<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(ResolveKernel, WritesTheScalarResolvesBitsWithGouraudColours) {
  if (!raster::resolveKernelAvailable() || !raster::rasterIsaAvailable(raster::RasterIsa::Avx512))
    GTEST_SKIP() << "no AVX-512 resolve kernel in this build or on this CPU";
  const Scene scene = randomTriangleScene(5000, 41u, 1.0f);
  constexpr int kW = 211, kH = 143;
  const FrameCamera camera = makeFrameCamera(*scene.camera, kW, kH);
  Expected<FrameGeometry> g = buildFrameGeometry(scene, camera);
  ASSERT_TRUE(bool(g));
  addRandomGouraudColours(*g, 5u);
  for (int tile : {16, 40, 64}) {
    RasterSettings simd, scalar;
    simd.tile_size = scalar.tile_size = tile;
    simd.gouraud = scalar.gouraud = true;
    // The kernel's coefficient planes too (the table's frames have none).
    simd.per_pixel_coefficients = scalar.per_pixel_coefficients = true;
    simd.isa = raster::RasterIsa::Avx512;
    scalar.isa = raster::RasterIsa::Scalar;
    GBuffer a, b;
    renderGBuffer(*g, camera, simd, a);
    renderGBuffer(*g, camera, scalar, b);
    const std::string what = "tile " + std::to_string(tile);
    size_t covered = 0;
    for (size_t p = 0; p < a.pixelCount(); ++p) covered += isCovered(a.visibility[p]);
    ASSERT_GT(covered, a.pixelCount() / 2) << what;
    EXPECT_TRUE(sameBits(a.visibility, b.visibility)) << what;
    EXPECT_TRUE(sameBits(a.view_depth, b.view_depth)) << what;
    EXPECT_TRUE(sameBits(a.material, b.material)) << what;
    const Plane3* planes_a[] = {&a.position, &a.normal, &a.ka, &a.kd, &a.ks, &a.ke, &a.gouraud};
    const Plane3* planes_b[] = {&b.position, &b.normal, &b.ka, &b.kd, &b.ks, &b.ke, &b.gouraud};
    for (size_t k = 0; k < std::size(planes_a); ++k) {
      EXPECT_TRUE(sameBits(planes_a[k]->x, planes_b[k]->x) &&
                  sameBits(planes_a[k]->y, planes_b[k]->y) &&
                  sameBits(planes_a[k]->z, planes_b[k]->z))
          << what << ", plane group " << k;
    }
    EXPECT_TRUE(sameBits(a.shininess, b.shininess)) << what;
    // The colours are not all zero: the planes were written.
    bool lit = false;
    for (size_t p = 0; p < a.pixelCount() && !lit; ++p) lit = a.gouraud.x[p] > 0.0f;
    EXPECT_TRUE(lit) << what;
  }
}

}  // namespace
}  // namespace tessera
