// The default scene in assets/ loads with the counts its generator
// (assets/make_default_scene.py) prints, and renders as the reference
// renderer does.
#include <gtest/gtest.h>

#include <tessera/gltf.h>
#include <tessera/renderer.h>

#include "reference/compare.h"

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

// The whole frame against the reference renderer (tests/reference/): two
// point lights, a spot and a distant light, metallic-roughness materials
// with extras.phong overrides, emissive lamps, double-sided walls seen from
// inside. (Was RendersFullyCoveredAndLit: any mean in (0.15, 0.9) passed.)
TEST(DefaultScene, RendersAsTheReferenceRendererDoes) {
  Expected<LoadedScene> loaded = loadGltf(kRoom);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  reference::RefSettings s;
  s.width = 160;
  s.height = 90;
  s.variants = {reference::Variant::Phong, reference::Variant::Flat};
  Expected<Frame> frame = render(loaded->scene, reference::librarySettings(s));
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_TRUE(frame->warnings.empty());
  const reference::RefFrame ref = reference::renderReference(loaded->scene, s);
  // The camera is inside the room: every pixel the reference is sure of sees a surface.
  size_t background = 0;
  for (const reference::RefPixel& p : ref.px) background += !p.covered && !p.ambiguous;
  EXPECT_EQ(background, 0u);
  reference::compareFrames(*frame, ref, reference::Tolerances{}, "default scene");
}

}  // namespace
}  // namespace tessera
