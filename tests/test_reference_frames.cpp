// Whole frames against the reference renderer (tests/reference/): every
// light type, both specular models, both ambient modes, every shading
// variant, two-sided materials from behind, textures and alpha masks, the
// default rig and camera, perspective and orthographic cameras. The
// reference is an independent double-precision ray caster written from
// docs/shading-model.md and docs/scene-conventions.md; the tolerances are
// in tests/reference/compare.h with their reasons.
#include <gtest/gtest.h>

#include "reference/compare.h"
#include "reference/scenes.h"

namespace reference {
namespace {

using tessera::Scene;

Scene withLights(Scene s, std::initializer_list<tessera::Light> lights) {
  s.lights.assign(lights.begin(), lights.end());
  return s;
}

Scene allLights(bool ortho) {
  using namespace scenes;
  return withLights(room(ortho), {pointLight(), rangedPointLight(), softSpot(), hardSpot(),
                                  distantLight(), ambientLight()});
}

RefSettings size(int w, int h) {
  RefSettings s;
  s.width = w;
  s.height = h;
  return s;
}

TEST(ReferenceFrames, PointLightsPhongPerspective) {
  using namespace scenes;
  renderAndCompare(withLights(room(false), {pointLight(), rangedPointLight()}), size(240, 135), {},
                   "point lights");
}

TEST(ReferenceFrames, SpotLightsSoftAndHardEdged) {
  using namespace scenes;
  renderAndCompare(withLights(room(false), {softSpot(), hardSpot()}), size(240, 135), {}, "spots");
}

TEST(ReferenceFrames, DistantAndAmbientLightsOrthographic) {
  using namespace scenes;
  renderAndCompare(withLights(room(true), {distantLight(), ambientLight()}), size(240, 135), {},
                   "distant + ambient, orthographic");
}

TEST(ReferenceFrames, BlinnPhongSpecularEveryLight) {
  RefSettings s = size(240, 135);
  s.blinn = true;
  s.blinn_scale = 3.0;
  renderAndCompare(allLights(false), s, {}, "blinn");
}

TEST(ReferenceFrames, OpenGLAmbientEveryLight) {
  RefSettings s = size(240, 135);
  s.gl_ambient = true;
  renderAndCompare(allLights(false), s, {}, "OpenGL ambient");
}

TEST(ReferenceFrames, OpenGLAmbientBlinnOrthographic) {
  RefSettings s = size(240, 135);
  s.gl_ambient = true;
  s.blinn = true;
  renderAndCompare(allLights(true), s, {}, "OpenGL ambient, blinn, orthographic");
}

TEST(ReferenceFrames, EveryVariantPerspective) {
  RefSettings s = size(240, 135);
  s.variants = {Variant::Phong, Variant::Gouraud, Variant::Flat, Variant::Toon};
  renderAndCompare(allLights(false), s, {}, "variants");
}

TEST(ReferenceFrames, EveryVariantOrthographic) {
  RefSettings s = size(240, 135);
  s.variants = {Variant::Phong, Variant::Gouraud, Variant::Flat, Variant::Toon};
  s.toon_bands = 3;
  s.outline.width = 2;
  renderAndCompare(allLights(true), s, {}, "variants, orthographic");
}

TEST(ReferenceFrames, GouraudAndFlatOnBigTrianglesPerspective) {
  using namespace scenes;
  RefSettings s = size(240, 135);
  s.variants = {Variant::Gouraud, Variant::Flat};
  renderAndCompare(withLights(coarse(false), {pointLight(), softSpot(), distantLight()}), s, {},
                   "coarse gouraud/flat");
}

TEST(ReferenceFrames, TexturedAndMaskedPerspective) {
  RefSettings s = size(240, 135);
  s.variants = {Variant::Phong, Variant::Toon, Variant::Gouraud};
  renderAndCompare(scenes::textured(false), s, {}, "textured perspective");
}

TEST(ReferenceFrames, TexturedAndMaskedOrthographic) {
  RefSettings s = size(240, 135);
  s.variants = {Variant::Phong, Variant::Flat};
  renderAndCompare(scenes::textured(true), s, {}, "textured orthographic");
}

TEST(ReferenceFrames, DefaultRigAndDefaultCameraMetallicRoughness) {
  RefSettings s = size(240, 135);
  s.variants = {Variant::Phong, Variant::Gouraud};
  Tolerances tol;
  tol.min_compared = 0.1;  // the default framing fits the bounding sphere: small objects
  renderAndCompare(scenes::defaults(), s, tol, "default rig and camera");
}

// The settings a caller leaves alone are the documented defaults
// (docs/shading-model.md, section 9): Phong specular, seed ambient, Blinn
// scale 4 once Blinn-Phong is chosen, toon with 4 bands, the 0.5 specular
// threshold and 1-pixel outlines at depth 0.05 and normal 0.5. The library
// renders from a default RenderSettings; the reference from the defaults
// written out here. Was Toon.DefaultsAreFourBandsAndHalfThreshold, which
// restated the constants.
TEST(ReferenceFrames, DefaultSettingsAreTheDocumentedDefaults) {
  const Scene scene = allLights(false);
  RefSettings documented = size(200, 112);
  documented.variants = {Variant::Phong, Variant::Toon};
  documented.blinn = false;
  documented.gl_ambient = false;
  documented.toon_bands = 4;
  documented.outline = {1, 0.05, 0.5};
  for (const bool blinn : {false, true}) {
    tessera::RenderSettings lib;
    lib.width = documented.width;
    lib.height = documented.height;
    lib.variants = {tessera::ShadingVariant::Phong, tessera::ShadingVariant::Toon};
    if (blinn) lib.shading.specular = tessera::SpecularModel::BlinnPhong;
    documented.blinn = blinn;
    documented.blinn_scale = 4.0;
    tessera::Expected<tessera::Frame> frame = tessera::render(scene, lib);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    compareFrames(*frame, renderReference(scene, documented), {},
                  blinn ? "defaults with Blinn-Phong" : "defaults");
  }
}

}  // namespace
}  // namespace reference
