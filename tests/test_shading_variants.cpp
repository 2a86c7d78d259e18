// The four shading variants of SHADING.md from one raster pass: Gouraud
// equals Phong where every pixel centre is a vertex and differs inside a
// coarse mesh; flat is one colour per polygon, the sum at its centroid with
// its face normal; toon has exactly `bands` diffuse levels and outlines.
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include <tessera/renderer.h>
#include "lighting/light_terms.h"
#include "lighting/shade_point.h"
#include "lighting_fixtures.h"

namespace tessera {
namespace {

constexpr int kSide = 48;

// An orthographic camera looking down -Z whose pixel (x, y) centre is the
// world point (x + 0.5, kSide - y - 0.5): one world unit per pixel.
Camera pixelCamera() {
  Camera c;
  c.projection = ProjectionType::Orthographic;
  c.ymag = kSide / 2.0f;
  c.xmag = kSide / 2.0f;
  c.znear = 0.1f;
  c.zfar = 100.0f;
  c.camera_to_world[3] = Vec4(kSide / 2.0f, kSide / 2.0f, 10.0f, 1.0f);
  return c;
}

// A plane at z = 0 split into cells of `step` pixels, vertices on pixel centres.
Mesh gridPlane(int step) {
  Mesh m;
  const int n = (kSide - 1) / step;  // cells per side, covering centres 0.5 .. 0.5 + n step
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      m.positions.push_back(Vec3(0.5f + float(i * step), 0.5f + float(j * step), 0.0f));
      m.normals.push_back(Vec3(0, 0, 1));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  }
  return m;
}

Scene planeScene(int step) {
  Scene s;
  s.meshes.push_back(gridPlane(step));
  Material m = phongMaterial(Vec3(0.7f, 0.5f, 0.3f), Vec3(0.6f), 20.0f, Vec3(0.1f));
  s.materials.push_back(m);
  s.instances.push_back({0, Mat4(1.0f)});
  Light l;
  l.type = LightType::Point;
  l.position = Vec3(20.0f, 25.0f, 3.0f);  // close: lighting varies fast across the plane
  l.attenuation = Vec3(1.0f, 0.05f, 0.01f);
  s.lights.push_back(l);
  s.ambient = Vec3(0.05f);
  s.camera = pixelCamera();
  return s;
}

Frame renderVariants(const Scene& scene, std::vector<ShadingVariant> variants, int bands = 4,
                     int outline = 1) {
  RenderSettings settings;
  settings.width = kSide;
  settings.height = kSide;
  settings.variants = std::move(variants);
  settings.shading.toon.bands = bands;
  settings.shading.toon.outline_width = outline;
  Expected<Frame> f = render(scene, settings);
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().message);
  return std::move(f).value();
}

Vec3 pixel(const RgbaImage& img, size_t p) { return Vec3(img.r[p], img.g[p], img.b[p]); }

TEST(ShadingVariants, GouraudEqualsPhongWhereEveryPixelCentreIsAVertex) {
  const Frame f = renderVariants(planeScene(1), {ShadingVariant::Phong, ShadingVariant::Gouraud});
  const RgbaImage& phong = *f.image(ShadingVariant::Phong);
  const RgbaImage& gouraud = *f.image(ShadingVariant::Gouraud);
  size_t covered = 0;
  for (size_t p = 0; p < f.gbuffer.pixelCount(); ++p) {
    if (!isCovered(f.gbuffer.visibility[p])) continue;
    ++covered;
    const Vec3 a = pixel(phong, p), b = pixel(gouraud, p);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(a[c], b[c], 1e-3f * std::abs(b[c]) + 1e-6f) << p;
  }
  EXPECT_GT(covered, size_t(40 * 40));
}

TEST(ShadingVariants, GouraudDiffersFromPhongInsideACoarseMesh) {
  const Frame f = renderVariants(planeScene(46), {ShadingVariant::Phong, ShadingVariant::Gouraud});
  const RgbaImage& phong = *f.image(ShadingVariant::Phong);
  const RgbaImage& gouraud = *f.image(ShadingVariant::Gouraud);
  // Under the light, the highlight falls inside one of two big triangles:
  // linear interpolation of vertex colours misses it.
  const size_t p = f.gbuffer.index(20, kSide - 1 - 25);
  ASSERT_TRUE(isCovered(f.gbuffer.visibility[p]));
  EXPECT_GT(pixel(phong, p).x, 2.0f * pixel(gouraud, p).x);
}

TEST(ShadingVariants, FlatIsTheSumAtEachPolygonsCentroidWithItsFaceNormal) {
  const Scene scene = testing::randomLitScene(8, 12);
  RenderSettings settings;
  settings.width = 120;
  settings.height = 80;
  settings.variants = {ShadingVariant::Flat};
  Expected<Frame> frame = render(scene, settings);
  ASSERT_TRUE(frame.ok());
  const RgbaImage& flat = *frame->image(ShadingVariant::Flat);
  const LightSet lights = prepareLights(scene.lights, scene.ambient, AmbientMode::Seed);
  std::map<uint32_t, Vec3> seen;
  for (size_t p = 0; p < frame->gbuffer.pixelCount(); ++p) {
    const uint32_t vis = frame->gbuffer.visibility[p];
    if (!isCovered(vis)) continue;
    auto [it, fresh] = seen.emplace(vis, pixel(flat, p));
    ASSERT_EQ(it->second, pixel(flat, p)) << "primitive " << primitiveOf(vis) << " not constant";
    if (!fresh) continue;
    // Recompute this polygon's colour from the scene: find its triangle.
    uint32_t prim = primitiveOf(vis);
    const MeshInstance* inst = nullptr;
    for (const MeshInstance& i : scene.instances) {
      const size_t n = scene.meshes[i.mesh].triangleCount();
      if (prim < n) {
        inst = &i;
        break;
      }
      prim -= uint32_t(n);
    }
    ASSERT_NE(inst, nullptr);
    const Mesh& mesh = scene.meshes[inst->mesh];
    Vec3 q[3];
    for (int k = 0; k < 3; ++k) {
      q[k] = Vec3(inst->object_to_world * Vec4(mesh.positions[mesh.indices[3 * prim + k]], 1.0f));
    }
    Vec3 n = glm::normalize(glm::cross(q[1] - q[0], q[2] - q[0]));
    if (isBackFace(vis)) n = -n;
    const Material& m = scene.materials[mesh.material];
    SurfacePoint sp;
    sp.position = (q[0] + q[1] + q[2]) / 3.0f;
    sp.normal = n;
    sp.view = glm::normalize(frame->camera.eye - sp.position);
    sp.ka = m.ambient;
    sp.kd = m.diffuse;
    sp.ks = m.specular;
    sp.ke = m.emission;
    sp.shininess = m.shininess;
    const Vec3 want = shadePoint(sp, lights, ShadingSettings{});
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(it->second[c], want[c], 1e-5f + 1e-5f * want[c]);
  }
  EXPECT_GT(seen.size(), 20u);
}

// A unit-diffuse sphere under one distant light from the side, nothing else:
// the toon image's value is exactly the quantized diffuse factor.
Scene toonSphere() {
  Scene s;
  Mesh sphere;
  const int seg = 96, rings = 48;
  for (int r = 0; r <= rings; ++r) {
    for (int g = 0; g <= seg; ++g) {
      const float th = kPi * float(r) / rings, ph = 2.0f * kPi * float(g) / seg;
      const Vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      sphere.positions.push_back(n * 18.0f + Vec3(kSide / 2.0f, kSide / 2.0f, 0.0f));
      sphere.normals.push_back(n);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int g = 0; g < seg; ++g) {
      const uint32_t a = uint32_t(r * (seg + 1) + g), b = a + uint32_t(seg + 1);
      sphere.indices.insert(sphere.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  }
  s.meshes.push_back(sphere);
  s.materials.push_back(phongMaterial(Vec3(1.0f), Vec3(0.0f), 1.0f));
  s.instances.push_back({0, Mat4(1.0f)});
  Light d;
  d.type = LightType::Distant;
  d.direction = glm::normalize(Vec3(-1.0f, -0.2f, -0.4f));
  d.specular = Vec3(0.0f);
  s.lights.push_back(d);
  s.camera = pixelCamera();
  return s;
}

TEST(ShadingVariants, ToonHasExactlyBandsDiffuseLevelsOnASphere) {
  for (int bands : {2, 4, 6}) {
    const Frame f = renderVariants(toonSphere(), {ShadingVariant::Toon}, bands, /*outline=*/0);
    const RgbaImage& toon = *f.image(ShadingVariant::Toon);
    std::set<float> levels;
    for (size_t p = 0; p < f.gbuffer.pixelCount(); ++p) {
      if (isCovered(f.gbuffer.visibility[p])) levels.insert(toon.r[p]);
    }
    ASSERT_EQ(levels.size(), size_t(bands)) << bands << " bands";
    int k = 0;
    for (float level : levels) EXPECT_FLOAT_EQ(level, float(k++) / float(bands - 1));
  }
}

TEST(ShadingVariants, ToonOutlinesTheSilhouette) {
  const Frame f = renderVariants(toonSphere(), {ShadingVariant::Toon}, 4, /*outline=*/1);
  const RgbaImage& toon = *f.image(ShadingVariant::Toon);
  const GBuffer& gb = f.gbuffer;
  size_t silhouette = 0;
  for (int y = 1; y + 1 < kSide; ++y) {
    for (int x = 1; x + 1 < kSide; ++x) {
      const size_t p = gb.index(x, y);
      if (!isCovered(gb.visibility[p])) continue;
      const bool edge = !isCovered(gb.visibility[gb.index(x - 1, y)]) ||
                        !isCovered(gb.visibility[gb.index(x + 1, y)]) ||
                        !isCovered(gb.visibility[gb.index(x, y - 1)]) ||
                        !isCovered(gb.visibility[gb.index(x, y + 1)]);
      if (!edge) continue;
      ++silhouette;
      EXPECT_EQ(pixel(toon, p), Vec3(0.0f)) << x << "," << y;
      EXPECT_EQ(toon.a[p], 1.0f);
    }
  }
  EXPECT_GT(silhouette, 50u);
}

}  // namespace
}  // namespace tessera
