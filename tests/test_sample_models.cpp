// Every sample model in ../shared/assets loads without warnings beyond the
// documented ones and renders a G-buffer that holds together: some coverage,
// finite attributes, unit normals, the textures decoded. Skipped, with the
// reason printed, when ../shared is absent (a fresh clone).
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/renderer.h>

#include "reference/compare.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;

#ifndef TESSERA_SHARED_DIR
#define TESSERA_SHARED_DIR ""
#endif

struct Model {
  const char* path;
  size_t textures;  // decoded textures (image x colour space) expected
  bool lights;      // the file has its own lights (else the default rig, with its warning)
};

// The one loader warning a sample model may give, and why: LightsPunctualLamp
// has a BLEND material (its glass), drawn opaque.
bool documentedLoaderWarning(const std::string& w) { return w.find("alphaMode BLEND") != std::string::npos; }

const Model kModels[] = {
    {"DamagedHelmet/DamagedHelmet.glb", 4, false},  // base, metal-rough, emissive, normal (occlusion unused)
    {"Duck/Duck.gltf", 1, false},
    {"Suzanne/Suzanne.gltf", 2, false},
    {"Cameras/Cameras.gltf", 0, false},
    {"LightsPunctualLamp/LightsPunctualLamp.gltf", 0, true},  // count checked >= 1 below
    {"GdxSpotLightTest/spotLightTest.gltf", 0, true},
};

class SampleModels : public ::testing::TestWithParam<Model> {
 protected:
  void SetUp() override {
    const fs::path shared(TESSERA_SHARED_DIR);
    if (shared.empty() || !fs::is_directory(shared / "assets"))
      GTEST_SKIP() << "../shared/assets is absent (TESSERA_SHARED_DIR=" << TESSERA_SHARED_DIR
                   << "): the sample-model tests need it";
    path_ = shared / "assets" / GetParam().path;
  }
  fs::path path_;
};

TEST_P(SampleModels, LoadsAndRendersAConsistentGBuffer) {
  Expected<LoadedScene> loaded = loadGltf(path_);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  for (const std::string& w : loaded->warnings)
    EXPECT_TRUE(documentedLoaderWarning(w)) << "unexpected warning: " << w;
  const Scene& scene = loaded->scene;
  if (std::string(GetParam().path).find("Lamp") != std::string::npos) {
    EXPECT_GE(scene.textures.size(), 4u);
  } else {
    EXPECT_EQ(scene.textures.size(), GetParam().textures);
  }
  EXPECT_EQ(!scene.lights.empty(), GetParam().lights);

  RenderSettings settings;
  settings.width = 160;
  settings.height = 120;
  settings.threads = 2;
  Expected<Frame> frame = render(scene, settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  for (const std::string& w : frame->warnings)
    EXPECT_TRUE(w.find("default light rig") != std::string::npos && !GetParam().lights)
        << "unexpected warning: " << w;

  const GBuffer& gb = frame->gbuffer;
  const RgbaImage& image = *frame->image(ShadingVariant::Phong);
  size_t covered = 0;
  for (int y = 0; y < gb.height; ++y) {
    for (int x = 0; x < gb.width; ++x) {
      const size_t p = gb.index(x, y);
      ASSERT_TRUE(std::isfinite(image.r[p]) && std::isfinite(image.g[p]) &&
                  std::isfinite(image.b[p]))
          << x << "," << y;
      if (!isCovered(gb.visibility[p])) continue;
      ++covered;
      const Vec3 n = gb.normal.get(p);
      ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f) << x << "," << y;
      ASSERT_TRUE(isFinite(gb.position.get(p))) << x << "," << y;
      const SurfaceCoefficients c = gb.coefficients(p);
      for (const Vec3& v : {c.ka, c.kd, c.ks, c.ke}) {
        ASSERT_TRUE(isFinite(v)) << x << "," << y;
        ASSERT_GE(std::fmin(v.x, std::fmin(v.y, v.z)), 0.0f);
      }
      ASSERT_TRUE(std::isfinite(c.shininess) && c.shininess >= 0.0f);
      ASSERT_TRUE(std::isfinite(gb.view_depth[p]) && gb.view_depth[p] > 0.0f);
    }
  }
  // Every model is framed by its camera or the default framing: it is seen.
  EXPECT_GT(covered, gb.pixelCount() / 50) << "covered " << covered;
}

// Models exempt from the display check below, with the reason.
const char* displayExemption(const std::string& path) {
  // GdxSpotLightTest: a thin slab (its "Cube") lit only by one narrow spot
  // light from above, and no camera: SCENES.md's default view looks along -Z
  // at the slab edge-on, which the light never reaches, so the frame is black
  // (the README's gallery views it with --look-from 4,9,7).
  if (path.find("spotLightTest") != std::string::npos)
    return "its one spot light reaches nothing the default view sees (the slab edge-on)";
  return nullptr;
}

// Issue 16: with default options (exposure 0, the neutral operator, 8 bits),
// the PNG a model gives is neither blown out nor black. Over the covered
// pixels, at most 1% may be clipped white (255 in every channel) and the
// mean display value (channels / 255) must reach 0.02.
TEST_P(SampleModels, DefaultDisplayImageIsNeitherClippedNorDark) {
  if (const char* reason = displayExemption(GetParam().path)) GTEST_SKIP() << "exempt: " << reason;
  Expected<LoadedScene> loaded = loadGltf(path_);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  RenderSettings settings;
  settings.width = 640;
  settings.height = 360;
  settings.threads = 2;
  Expected<Frame> frame = render(loaded->scene, settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  const fs::path png = fs::temp_directory_path() /
                       ("tessera-display-" + std::to_string(::getpid()) + "-" +
                        fs::path(GetParam().path).stem().string() + ".png");
  ASSERT_TRUE(writeFramePng(png, *frame->image(ShadingVariant::Phong)).ok());

  // Read back as a viewer would: 8-bit RGB.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, png.c_str())) << image.message;
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> rgb(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) << image.message;
  fs::remove(png);
  const GBuffer& gb = frame->gbuffer;
  ASSERT_EQ(rgb.size(), 3 * gb.pixelCount());

  size_t covered = 0, white = 0;
  double sum = 0.0;
  for (size_t p = 0; p < gb.pixelCount(); ++p) {
    if (!isCovered(gb.visibility[p])) continue;
    ++covered;
    const png_byte* px = &rgb[3 * p];
    if (px[0] == 255 && px[1] == 255 && px[2] == 255) ++white;
    sum += (double(px[0]) + double(px[1]) + double(px[2])) / (3.0 * 255.0);
  }
  ASSERT_GT(covered, 0u);
  const double clipped = double(white) / double(covered);
  const double mean = sum / double(covered);
  std::printf("%s: %zu covered pixels, %.3f%% clipped white, mean display value %.4f\n",
              GetParam().path, covered, 100.0 * clipped, mean);
  EXPECT_LE(clipped, 0.01) << GetParam().path;
  EXPECT_GE(mean, 0.02) << GetParam().path;
}

// The real files against the reference renderer (tests/reference/): every
// G-buffer plane and the Phong image at 160x90 from each model's default
// view, with the whole-frame comparison's stated tolerances. The reference
// has no normal maps, so both render the models with their normal textures
// taken off; everything else (accessors, hierarchy, cameras, lights,
// textures and samplers, the material mapping) is the file's.
TEST_P(SampleModels, FrameMatchesTheReferenceRenderer) {
  Expected<LoadedScene> loaded = loadGltf(path_);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  Scene scene = std::move(loaded->scene);
  for (Material& m : scene.materials) m.normal_texture = TextureRef{};
  for (Mesh& mesh : scene.meshes) mesh.tangents.clear();
  reference::RefSettings settings;
  settings.width = 160;
  settings.height = 90;
  reference::Tolerances tolerances;
  // A model seen whole covers a few percent of the frame and more: compare
  // what it covers (the default 25% is for the generated scenes).
  tolerances.min_compared = 0.01;
  // 2048-texel textures minified ~40x: the mip level comes from float UV
  // derivatives (relative error ~1e-5 against the reference's double ones),
  // which moves the trilinear blend between levels and so the sampled base
  // colour, metallic and roughness by up to ~5e-5 relative; shininess,
  // 2 / rho^4 - 2, amplifies roughness's error 4x. Measured worst: 4.6x the
  // generated scenes' 2e-5, so 2e-4 here.
  tolerances.coefficient = 2e-4;
  reference::renderAndCompare(scene, settings, tolerances, GetParam().path);
}

INSTANTIATE_TEST_SUITE_P(SharedAssets, SampleModels, ::testing::ValuesIn(kModels),
                         [](const ::testing::TestParamInfo<Model>& param) {
                           std::string name = fs::path(param.param.path).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(SampleCameras, CamerasModelKeepsBothCamerasForSelection) {
  const fs::path file = fs::path(TESSERA_SHARED_DIR) / "assets/Cameras/Cameras.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent";
  Expected<LoadedScene> loaded = loadGltf(file);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Scene& scene = loaded->scene;
  ASSERT_EQ(scene.cameras.size(), 2u);
  Expected<Camera> first = selectCamera(scene, "0");
  Expected<Camera> second = selectCamera(scene, "1");
  ASSERT_TRUE(first && second);
  EXPECT_NE(first->projection, second->projection);
  Expected<Camera> none = selectCamera(scene, "nope");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().kind, ErrorKind::Usage);
  for (const Camera& c : scene.cameras) {
    Expected<Camera> by_name = selectCamera(scene, c.name);
    ASSERT_TRUE(by_name.ok()) << c.name;
  }
  // Both render.
  for (const char* which : {"0", "1"}) {
    Scene s = scene;
    s.camera = *selectCamera(scene, which);
    RenderSettings settings;
    settings.width = 64;
    settings.threads = 2;
    Expected<Frame> frame = render(s, settings);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    size_t covered = 0;
    for (size_t p = 0; p < frame->gbuffer.pixelCount(); ++p)
      covered += isCovered(frame->gbuffer.visibility[p]);
    EXPECT_GT(covered, 0u) << which;
  }
}

TEST(DefaultCamera, FovAndLookFromLookAtOverrideTheFraming) {
  const fs::path file = fs::path(TESSERA_SHARED_DIR) / "assets/Suzanne/Suzanne.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent";
  Expected<LoadedScene> loaded = loadGltf(file);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  RenderSettings settings;
  settings.width = 64;
  settings.height = 64;
  settings.threads = 2;
  settings.look_from = Vec3(5, 0, 0);
  settings.look_at = Vec3(0, 0, 0);
  settings.fov = 0.5f;
  Expected<Frame> frame = render(loaded->scene, settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_NEAR(frame->camera.eye.x, 5.0f, 1e-5f);
  EXPECT_NEAR(frame->camera.forward.x, -1.0f, 1e-5f);
  EXPECT_NEAR(frame->camera.camera.yfov, 0.5f, 1e-6f);
  EXPECT_NEAR(frame->camera.up.y, 1.0f, 1e-5f);
}

}  // namespace
}  // namespace tessera
