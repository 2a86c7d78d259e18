// The SIMD texture path (gbuffer/resolve_avx512.cpp) against the scalar
// reference (scene/texture_sampling.h's sampleSlot and resolve.cpp's scalar
// resolve), bit for bit: the kernel repeats the reference's expressions in
// the same order without contraction, so any difference is a bug, and the
// tests allow none.
//
//   - the sampler alone over random textures (1x1 to 300x37, sRGB and
//     linear), every wrap mode and filter combination, texture transforms,
//     uv far outside [0, 1] (beyond the 2^20 reduction, NaN, infinities) and
//     derivatives from magnification past the last level (zero, NaN);
//   - whole G-buffers of a textured random-triangle scene (two materials,
//     four textures each, shared and unshared taps, both texcoord sets,
//     tangents given and computed, back faces) and of DamagedHelmet, SIMD
//     resolve against the scalar one, every plane.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/frame_camera.h>
#include <tessera/gbuffer.h>
#include <tessera/gltf.h>
#include <tessera/material.h>
#include <tessera/scene.h>
#include <tessera/texture.h>
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "gbuffer/raster_tile.h"
#include "gbuffer/resolve.h"
#include "gbuffer/resolve_kernel.h"
#include "scene/texture_sampling.h"
#include "random_triangles.h"

namespace tessera {
namespace {

bool kernelAvailable() {
#if TESSERA_TEST_HAVE_RESOLVE_AVX512
  return raster::resolveKernelAvailable() && raster::rasterIsaAvailable(raster::RasterIsa::Avx512);
#else
  return false;
#endif
}

std::shared_ptr<const Texture> randomTexture(std::mt19937& rng, int w, int h, ColorSpace cs) {
  std::vector<uint8_t> rgba(size_t(w) * size_t(h) * 4);
  std::uniform_int_distribution<int> byte(0, 255);
  for (uint8_t& b : rgba) b = uint8_t(byte(rng));
  return std::make_shared<const Texture>(makeTexture(rgba.data(), w, h, cs));
}

uint32_t bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

// A uv coordinate: mostly near [0, 1], some far outside, a few not finite.
float randomCoordinate(std::mt19937& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const float r = unit(rng);
  if (r < 0.6f) return -0.25f + 1.5f * unit(rng);
  if (r < 0.85f) return -40.0f + 80.0f * unit(rng);
  if (r < 0.95f) return (unit(rng) < 0.5f ? -1.0f : 1.0f) * std::ldexp(1.0f + unit(rng), 20 + int(8 * unit(rng)));
  const float odd[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity(), 0.0f, 1.0f, -1.0f};
  return odd[size_t(unit(rng) * 5.999f)];
}

// A derivative: 2^-14 to 2^4 of the uv range per pixel (magnified to past
// the last level), signed; sometimes zero or NaN.
float randomDerivative(std::mt19937& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const float r = unit(rng);
  if (r < 0.05f) return 0.0f;
  if (r < 0.07f) return std::numeric_limits<float>::quiet_NaN();
  return (unit(rng) < 0.5f ? -1.0f : 1.0f) * std::exp2(-14.0f + 18.0f * unit(rng));
}

// Random texels, except that each channel is 0 in 4x4 blocks (two blocks
// in three, a different pattern per channel): black regions as in the
// helmet's emissive map, where whole footprints read only zero codes.
std::shared_ptr<const Texture> blockyTexture(std::mt19937& rng, int w, int h, ColorSpace cs) {
  std::vector<uint8_t> rgba(size_t(w) * size_t(h) * 4);
  std::uniform_int_distribution<int> byte(1, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c)
        rgba[(size_t(y) * size_t(w) + size_t(x)) * 4 + size_t(c)] =
            (x / 4 + y / 4 + c) % 3 == 0 ? uint8_t(byte(rng)) : uint8_t(0);
  return std::make_shared<const Texture>(makeTexture(rgba.data(), w, h, cs));
}

using TextureMaker = std::shared_ptr<const Texture> (*)(std::mt19937&, int, int, ColorSpace);

struct SamplerComparison {
  size_t compared = 0, minified = 0;
  size_t zero = 0;  // channels that sampled to exactly 0
};

// sampleSlotAvx512 against sampleSlot, bit for bit, on textures of many
// sizes (non-power-of-two, 1xN) from make, every wrap mode and filter, with
// and without mips and transforms, at random (also far and non-finite) uv.
void compareWithScalarSampler(std::mt19937& rng, TextureMaker make, SamplerComparison& out) {
  const int sizes[][2] = {{1, 1}, {2, 2}, {3, 5}, {64, 64}, {300, 37}, {16, 128}, {7, 1}};
  const Wrap wraps[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};
  const Filter filters[] = {Filter::Nearest, Filter::Linear};
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  size_t& compared = out.compared;
  size_t& minified = out.minified;
  for (const auto& size : sizes) {
    for (ColorSpace cs : {ColorSpace::Linear, ColorSpace::Srgb}) {
      std::vector<std::shared_ptr<const Texture>> textures = {make(rng, size[0], size[1], cs)};
      for (int config = 0; config < 48; ++config) {
        TextureRef ref;
        ref.texture = 0;
        ref.sampler.wrap_s = wraps[config % 3];
        ref.sampler.wrap_t = wraps[(config / 3) % 3];
        ref.sampler.mag = filters[(config / 9) % 2];
        ref.sampler.min = filters[(config / 18) % 2];
        ref.sampler.mipmaps = config % 4 != 3;
        ref.sampler.mip = filters[(config / 2) % 2];
        if (config % 5 == 2) {
          ref.transform.offset = Vec2(unit(rng) - 0.5f, 2.0f * unit(rng));
          ref.transform.rotation = 6.0f * unit(rng);
          ref.transform.scale = Vec2(0.1f + 3.0f * unit(rng), 0.1f + 3.0f * unit(rng));
        }
        const TextureSlot slot = makeTextureSlot(ref, textures);
        ASSERT_TRUE(slot.simd);
        for (int round = 0; round < 40; ++round) {
          const int lanes = 1 + round % 8;
          float u[8], v[8], dudx[8], dvdx[8], dudy[8], dvdy[8], rgba[32];
          for (int i = 0; i < 8; ++i) {
            u[i] = randomCoordinate(rng);
            v[i] = randomCoordinate(rng);
            dudx[i] = randomDerivative(rng);
            dvdx[i] = randomDerivative(rng);
            dudy[i] = randomDerivative(rng);
            dvdy[i] = randomDerivative(rng);
            if (round % 3 == 0) {  // the lanes of a pixel row: the same footprint, nearby uv
              u[i] = u[0] + float(i) * dudx[0];
              v[i] = v[0] + float(i) * dvdx[0];
              dudx[i] = dudx[0], dvdx[i] = dvdx[0], dudy[i] = dudy[0], dvdy[i] = dvdy[0];
            }
          }
#if TESSERA_TEST_HAVE_RESOLVE_AVX512
          raster::sampleSlotAvx512(slot, lanes, u, v, dudx, dvdx, dudy, dvdy, rgba);
#endif
          for (int i = 0; i < lanes; ++i) {
            const Vec4 expected =
                sampleSlot(slot, Vec2(u[i], v[i]), Vec2(dudx[i], dvdx[i]), Vec2(dudy[i], dvdy[i]));
            for (int c = 0; c < 4; ++c) {
              out.zero += bits(expected[c]) == 0;
              ASSERT_EQ(bits(rgba[c * 8 + i]), bits(expected[c]))
                  << "texture " << size[0] << "x" << size[1] << (cs == ColorSpace::Srgb ? " sRGB" : "")
                  << ", config " << config << ", channel " << c << ": uv (" << u[i] << ", " << v[i]
                  << "), dx (" << dudx[i] << ", " << dvdx[i] << "), dy (" << dudy[i] << ", " << dvdy[i]
                  << "): " << rgba[c * 8 + i] << " against " << expected[c];
            }
            ++compared;
            const float w = float(size[0]), h = float(size[1]);
            minified += std::fmax(dudx[i] * w * dudx[i] * w, dudy[i] * w * dudy[i] * w) +
                            std::fmax(dvdx[i] * h * dvdx[i] * h, dvdy[i] * h * dvdy[i] * h) > 4.0f;
          }
        }
      }
    }
  }
}

TEST(TextureSamplingSimd, KernelSamplerGivesTheScalarSamplersBits) {
  if (!kernelAvailable()) GTEST_SKIP() << "no AVX-512 resolve kernel in this build or on this CPU";
  std::mt19937 rng(1234u);
  SamplerComparison result;
  compareWithScalarSampler(rng, randomTexture, result);
  EXPECT_GT(result.compared, 50000u);
  EXPECT_GT(result.minified, result.compared / 4);  // the mip levels were exercised, not only level 0
}

// Footprints that read only zero codes in a channel (the kernel's shortcut
// for them) and footprints beside them still get the scalar sampler's bits.
TEST(TextureSamplingSimd, KernelSamplerGivesTheScalarSamplersBitsInBlackRegions) {
  if (!kernelAvailable()) GTEST_SKIP() << "no AVX-512 resolve kernel in this build or on this CPU";
  std::mt19937 rng(99u);
  SamplerComparison result;
  compareWithScalarSampler(rng, blockyTexture, result);
  EXPECT_GT(result.compared, 50000u);
  // Both kinds of channel were sampled: exact zeros and others.
  EXPECT_GT(result.zero, result.compared / 10);
  EXPECT_LT(result.zero, result.compared * 3);
}

template <class T>
bool sameBits(const Plane<T>& a, const Plane<T>& b) {
  return a.size() == b.size() && (a.size() == 0 || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every plane of two G-buffers, bit for bit; the first differing plane named.
void expectSameGBuffer(const GBuffer& a, const GBuffer& b, const std::string& what) {
  EXPECT_TRUE(sameBits(a.visibility, b.visibility)) << what;
  EXPECT_TRUE(sameBits(a.view_depth, b.view_depth)) << what;
  EXPECT_TRUE(sameBits(a.material, b.material)) << what;
  EXPECT_EQ(a.hasPerPixelCoefficients(), b.hasPerPixelCoefficients()) << what;
  const Plane<float>* pa[] = {&a.position.x, &a.position.y, &a.position.z, &a.normal.x, &a.normal.y,
                              &a.normal.z,   &a.ka.x,       &a.ka.y,       &a.ka.z,     &a.kd.x,
                              &a.kd.y,       &a.kd.z,       &a.ks.x,       &a.ks.y,     &a.ks.z,
                              &a.ke.x,       &a.ke.y,       &a.ke.z,       &a.shininess};
  const Plane<float>* pb[] = {&b.position.x, &b.position.y, &b.position.z, &b.normal.x, &b.normal.y,
                              &b.normal.z,   &b.ka.x,       &b.ka.y,       &b.ka.z,     &b.kd.x,
                              &b.kd.y,       &b.kd.z,       &b.ks.x,       &b.ks.y,     &b.ks.z,
                              &b.ke.x,       &b.ke.y,       &b.ke.z,       &b.shininess};
  const char* names[] = {"position.x", "position.y", "position.z", "normal.x", "normal.y", "normal.z",
                         "ka.x", "ka.y", "ka.z", "kd.x", "kd.y", "kd.z", "ks.x", "ks.y", "ks.z",
                         "ke.x", "ke.y", "ke.z", "shininess"};
  for (size_t k = 0; k < std::size(pa); ++k) {
    if (sameBits(*pa[k], *pb[k])) continue;
    size_t first = 0;
    while (first < pa[k]->size() && bits((*pa[k])[first]) == bits((*pb[k])[first])) ++first;
    ADD_FAILURE() << what << ": plane " << names[k] << " differs first at pixel " << first << " ("
                  << (*pa[k])[first] << " against " << (*pb[k])[first] << ")";
  }
}

// The SIMD and the scalar resolve of the same frame, compared; returns the
// number of pixels whose kd varies from the material constants (textured).
size_t compareResolves(const Scene& scene, int width, int height, const std::string& what) {
  const Camera cam = scene.camera ? *scene.camera : defaultCamera(sceneBounds(scene));
  const FrameCamera camera = makeFrameCamera(cam, width, height);
  Expected<FrameGeometry> g = buildFrameGeometry(scene, camera);
  EXPECT_TRUE(bool(g));
  if (!g) return 0;
  size_t textured = 0;
  for (int tile : {16, 64, 100}) {
    RasterSettings simd, scalar;
    simd.tile_size = scalar.tile_size = tile;
    simd.isa = raster::RasterIsa::Avx512;
    scalar.isa = raster::RasterIsa::Scalar;
    GBuffer a, b;
    renderGBuffer(*g, camera, simd, a);
    renderGBuffer(*g, camera, scalar, b);
    expectSameGBuffer(a, b, what + ", tile " + std::to_string(tile));
    textured = 0;
    for (size_t p = 1; p < a.pixelCount(); ++p)
      textured += isCovered(a.visibility[p]) && a.visibility[p] == a.visibility[p - 1] &&
                  a.kd.x[p] != a.kd.x[p - 1];
  }
  return textured;
}

// Random triangles (tests/random_triangles.h) with both texcoord sets,
// tangents on mesh 0 (mesh 1's computed per triangle), and two materials of
// four textures: mesh 0's of different sizes, samplers and sets (one
// transformed); mesh 1's all 64x64 on one sampler (the kernel shares their
// taps), with some Phong fields fixed.
Scene texturedRandomScene() {
  Scene scene;
  Camera cam;
  cam.yfov = 0.9f;
  cam.znear = 0.1f;
  cam.zfar = kInfinity;
  cam.camera_to_world = Mat4(1.0f);
  scene.camera = cam;
  scene.materials.push_back(Material{});
  scene.meshes.emplace_back();
  scene.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  addRandomTriangles(scene, 3000, 99u);
  std::mt19937 rng(7u);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (Mesh& mesh : scene.meshes) {
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      mesh.texcoords.push_back(Vec2(-1.0f + 3.0f * unit(rng), -1.0f + 3.0f * unit(rng)) * (v % 7 == 0 ? 9.0f : 1.0f));
      mesh.texcoords1.push_back(Vec2(unit(rng), unit(rng)) * 0.3f);
    }
  }
  for (size_t v = 0; v < scene.meshes[0].positions.size(); ++v) {
    const Vec3 n = scene.meshes[0].normals[v];
    const Vec3 t = glm::normalize(glm::cross(n, Vec3(0.3f, 1.0f, 0.2f)));
    scene.meshes[0].tangents.push_back(Vec4(t, v % 2 ? 1.0f : -1.0f));
  }
  scene.textures = {randomTexture(rng, 64, 32, ColorSpace::Srgb), randomTexture(rng, 37, 91, ColorSpace::Linear),
                    randomTexture(rng, 128, 128, ColorSpace::Srgb), randomTexture(rng, 16, 16, ColorSpace::Linear),
                    randomTexture(rng, 64, 64, ColorSpace::Srgb), randomTexture(rng, 64, 64, ColorSpace::Linear),
                    randomTexture(rng, 64, 64, ColorSpace::Srgb), randomTexture(rng, 64, 64, ColorSpace::Linear)};
  auto ref = [](int texture, uint8_t set, Wrap s, Wrap t, Filter mag, Filter min, bool mip) {
    TextureRef r;
    r.texture = texture;
    r.texcoord = set;
    r.sampler.wrap_s = s;
    r.sampler.wrap_t = t;
    r.sampler.mag = mag;
    r.sampler.min = min;
    r.sampler.mipmaps = mip;
    return r;
  };
  Material& a = scene.materials[0];
  a.base_color = Vec4(0.9f, 0.8f, 0.7f, 1.0f);
  a.metallic = 0.6f;
  a.roughness = 0.7f;
  a.emission = Vec3(0.5f, 0.25f, 1.0f);
  a.normal_scale = 0.8f;
  a.base_color_texture = ref(0, 0, Wrap::Repeat, Wrap::MirroredRepeat, Filter::Linear, Filter::Linear, true);
  a.metallic_roughness_texture = ref(1, 1, Wrap::ClampToEdge, Wrap::Repeat, Filter::Nearest, Filter::Linear, true);
  a.emissive_texture = ref(2, 0, Wrap::MirroredRepeat, Wrap::ClampToEdge, Filter::Linear, Filter::Nearest, true);
  a.emissive_texture.sampler.mip = Filter::Nearest;
  a.emissive_texture.transform.offset = Vec2(0.25f, -0.5f);
  a.emissive_texture.transform.rotation = 0.7f;
  a.emissive_texture.transform.scale = Vec2(2.0f, 0.5f);
  a.normal_texture = ref(3, 0, Wrap::Repeat, Wrap::Repeat, Filter::Linear, Filter::Linear, false);
  Material& b = scene.materials[1];
  b.base_color = Vec4(1.0f);
  b.metallic = 1.0f;
  b.roughness = 1.0f;
  b.emission = Vec3(1.0f);
  b.phong_fixed = kPhongSpecular;
  b.specular = Vec3(0.3f);
  b.base_color_texture = ref(4, 0, Wrap::Repeat, Wrap::Repeat, Filter::Linear, Filter::Linear, true);
  b.metallic_roughness_texture = ref(5, 0, Wrap::Repeat, Wrap::Repeat, Filter::Linear, Filter::Linear, true);
  b.emissive_texture = ref(6, 0, Wrap::Repeat, Wrap::Repeat, Filter::Linear, Filter::Linear, true);
  b.normal_texture = ref(7, 0, Wrap::Repeat, Wrap::Repeat, Filter::Linear, Filter::Linear, true);
  return scene;
}

TEST(TextureSamplingSimd, TexturedResolveKernelWritesTheScalarResolvesBits) {
  if (!kernelAvailable()) GTEST_SKIP() << "no AVX-512 resolve kernel in this build or on this CPU";
  const Scene scene = texturedRandomScene();
  const size_t textured = compareResolves(scene, 203, 151, "random textured triangles");
  EXPECT_GT(textured, 5000u);  // the textures vary the coefficients (the kernel's textured path ran)
}

TEST(TextureSamplingSimd, DamagedHelmetResolveKernelWritesTheScalarResolvesBits) {
  if (!kernelAvailable()) GTEST_SKIP() << "no AVX-512 resolve kernel in this build or on this CPU";
  const std::filesystem::path file =
      std::filesystem::path(TESSERA_SHARED_DIR) / "assets/DamagedHelmet/DamagedHelmet.glb";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
  Expected<LoadedScene> loaded = loadGltf(file);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const size_t textured = compareResolves(loaded->scene, 480, 270, "DamagedHelmet");
  EXPECT_GT(textured, 3000u);  // of about 14,000 covered pixels
}

}  // namespace
}  // namespace tessera
