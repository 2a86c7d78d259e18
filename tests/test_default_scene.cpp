// The default scene in assets/ loads with the counts its generator
// (assets/make_default_scene.py) prints, and renders lit.
#include <gtest/gtest.h>

#include <tessera/gltf.h>
#include <tessera/renderer.h>

namespace tessera {
namespace {

const char* kRoom = TESSERA_SOURCE_DIR "/assets/default/room.gltf";

TEST(DefaultScene, LoadsWithTheGeneratorsCounts) {
  Expected<LoadedScene> loaded = loadGltf(kRoom);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Scene& s = loaded->scene;
  EXPECT_EQ(s.meshes.size(), 12u);  // glTF mesh primitives
  EXPECT_EQ(s.materials.size(), 8u);
  EXPECT_EQ(s.triangleCount(), 26920u);  // counting instanced meshes each time
  int point = 0, spot = 0, distant = 0;
  for (const Light& l : s.lights) {
    point += l.type == LightType::Point;
    spot += l.type == LightType::Spot;
    distant += l.type == LightType::Distant;
  }
  EXPECT_EQ(point, 2);
  EXPECT_EQ(spot, 1);
  EXPECT_EQ(distant, 1);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->name, "MainCamera");
  EXPECT_EQ(s.camera->projection, ProjectionType::Perspective);
  EXPECT_GT(s.ambient.x, 0.0f);
}

TEST(DefaultScene, RendersFullyCoveredAndLit) {
  Expected<LoadedScene> loaded = loadGltf(kRoom);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  RenderSettings settings;
  settings.width = 192;
  settings.height = 108;
  Expected<Frame> frame = render(loaded->scene, settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_TRUE(frame->warnings.empty());
  const RgbaImage& img = *frame->image(ShadingVariant::Phong);
  // The camera is inside the room: every pixel sees a surface, and the
  // picture is neither black nor blown out.
  double sum = 0.0;
  for (size_t i = 0; i < img.r.size(); ++i) {
    ASSERT_EQ(img.a[i], 1.0f) << "pixel " << i << " is background";
    ASSERT_TRUE(std::isfinite(img.r[i]) && std::isfinite(img.g[i]) && std::isfinite(img.b[i]));
    sum += (img.r[i] + img.g[i] + img.b[i]) / 3.0;
  }
  const double mean = sum / double(img.r.size());
  EXPECT_GT(mean, 0.15);
  EXPECT_LT(mean, 0.9);
}

}  // namespace
}  // namespace tessera
