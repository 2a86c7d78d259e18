// Determinism of every plane: the G-buffer (depth, visibility, view depth,
// position, normal, ka, kd, ks, ke, shininess, the Gouraud colours) and
// every variant's image are bit-identical for 1, 2 and 8 threads and raster
// tiles of 16, 64 and 128 pixels, on untextured and textured scenes (alpha
// masks and vertex colours included), and do not depend on what a reused
// Renderer drew before.
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include <tessera/renderer.h>

#include "reference/scenes.h"

namespace tessera {
namespace {

template <class T>
void expectSamePlane(const Plane<T>& a, const Plane<T>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(T)) != 0) {
      ADD_FAILURE() << what << " differs first at pixel " << i;
      return;
    }
  }
}

void expectSamePlane3(const Plane3& a, const Plane3& b, const std::string& what) {
  expectSamePlane(a.x, b.x, what + ".x");
  expectSamePlane(a.y, b.y, what + ".y");
  expectSamePlane(a.z, b.z, what + ".z");
}

void expectSameFrame(const Frame& a, const Frame& b, const std::string& what) {
  const GBuffer &g = a.gbuffer, &h = b.gbuffer;
  ASSERT_GT(g.pixelCount(), 0u);
  expectSamePlane(g.depth, h.depth, what + " depth");
  expectSamePlane(g.visibility, h.visibility, what + " visibility");
  expectSamePlane(g.view_depth, h.view_depth, what + " view depth");
  expectSamePlane3(g.position, h.position, what + " position");
  expectSamePlane3(g.normal, h.normal, what + " normal");
  EXPECT_TRUE(g.material.size() == h.material.size() &&
              std::equal(g.material.begin(), g.material.end(), h.material.begin()))
      << what << " material";
  ASSERT_EQ(g.material_coefficients.size(), h.material_coefficients.size()) << what;
  for (size_t m = 0; m < g.material_coefficients.size(); ++m) {
    const SurfaceCoefficients &c = g.material_coefficients[m], &d = h.material_coefficients[m];
    EXPECT_TRUE(c.ka == d.ka && c.kd == d.kd && c.ks == d.ks && c.ke == d.ke &&
                c.shininess == d.shininess)
        << what << " material " << m;
  }
  // The per-pixel planes where the frame has them (textured scenes).
  expectSamePlane3(g.ka, h.ka, what + " ka");
  expectSamePlane3(g.kd, h.kd, what + " kd");
  expectSamePlane3(g.ks, h.ks, what + " ks");
  expectSamePlane3(g.ke, h.ke, what + " ke");
  expectSamePlane(g.shininess, h.shininess, what + " shininess");
  expectSamePlane3(g.gouraud, h.gouraud, what + " gouraud");
  ASSERT_EQ(a.images.size(), b.images.size()) << what;
  for (size_t k = 0; k < a.images.size(); ++k) {
    const std::string v = what + " " + std::string(variantName(a.images[k].variant));
    const RgbaImage &x = a.images[k].image, &y = b.images[k].image;
    expectSamePlane(x.r, y.r, v + " R");
    expectSamePlane(x.g, y.g, v + " G");
    expectSamePlane(x.b, y.b, v + " B");
    expectSamePlane(x.a, y.a, v + " A");
  }
}

Scene litRoom() {
  using namespace reference::scenes;
  Scene s = room(false);
  s.lights = {pointLight(), rangedPointLight(), softSpot(), hardSpot(), distantLight(), ambientLight()};
  return s;
}

RenderSettings settingsFor(int threads, int tile) {
  RenderSettings s;
  s.width = 200;
  s.height = 120;
  s.threads = threads;
  s.tile_size = tile;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Gouraud, ShadingVariant::Flat,
                ShadingVariant::Toon};
  return s;
}

TEST(Determinism, EveryPlaneAndVariantIsBitIdenticalForAnyThreadsAndTileSize) {
  struct Named {
    const char* name;
    Scene scene;
  };
  const Named scenes[] = {{"room", litRoom()},
                          {"textured", reference::scenes::textured(false)},
                          {"textured orthographic", reference::scenes::textured(true)}};
  for (const Named& n : scenes) {
    Expected<Frame> base = render(n.scene, settingsFor(1, 16));
    ASSERT_TRUE(base.ok()) << base.error().message;
    // The frame shows something in every plane that could hide a race.
    size_t covered = 0;
    for (uint32_t v : base->gbuffer.visibility) covered += isCovered(v);
    ASSERT_GT(covered, base->gbuffer.pixelCount() / 4) << n.name;
    ASSERT_FALSE(base->gbuffer.gouraud.x.empty()) << n.name;
    Renderer reused(8);
    for (int threads : {1, 2, 8}) {
      for (int tile : {16, 64, 128}) {
        const std::string what = std::string(n.name) + ", " + std::to_string(threads) +
                                 " threads, tile " + std::to_string(tile);
        Expected<Frame> f = render(n.scene, settingsFor(threads, tile));
        ASSERT_TRUE(f.ok()) << f.error().message;
        expectSameFrame(*f, *base, what);
        // The same through a Renderer that drew the other scenes before.
        Frame frame;
        ASSERT_TRUE(reused.render(scenes[(&n - scenes + 1) % 3].scene, settingsFor(threads, tile), frame).ok());
        ASSERT_TRUE(reused.render(n.scene, settingsFor(threads, tile), frame).ok());
        expectSameFrame(frame, *base, what + ", reused renderer");
      }
    }
  }
}

}  // namespace
}  // namespace tessera
