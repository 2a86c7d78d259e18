// The four shading variants of SHADING.md from one raster pass: Gouraud
// equals Phong where every pixel centre is a vertex and differs inside a
// coarse mesh; flat is one colour per polygon, the sum at its centroid with
// its face normal; toon has exactly `bands` diffuse levels and outlines.
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include <tessera/renderer.h>
#include "lighting_fixtures.h"
#include "reference/compare.h"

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

// Two big triangles under a close point light: Phong and Gouraud both as
// the reference renders them, and far apart (the highlight falls inside a
// triangle, where interpolated vertex colours miss it). Was
// GouraudDiffersFromPhongInsideACoarseMesh (one pixel, "2x").
TEST(ShadingVariants, GouraudAndPhongMatchTheReferenceOnACoarseMesh) {
  const Scene scene = planeScene(46);
  reference::RefSettings rs;
  rs.width = rs.height = kSide;
  rs.variants = {reference::Variant::Phong, reference::Variant::Gouraud};
  const Frame f = renderVariants(scene, {ShadingVariant::Phong, ShadingVariant::Gouraud});
  const reference::RefFrame ref = reference::renderReference(scene, rs);
  reference::compareFrames(f, ref, reference::Tolerances{}, "coarse plane");
  // The reference's two variants differ by more than 20% over a good part
  // of the plane, so matching both is not matching one twice.
  const reference::RefImage& phong = ref.image(reference::Variant::Phong);
  const reference::RefImage& gouraud = ref.image(reference::Variant::Gouraud);
  size_t apart = 0;
  for (size_t p = 0; p < ref.px.size(); ++p) {
    if (ref.px[p].covered && std::abs(phong.rgb[p].x - gouraud.rgb[p].x) > 0.2 * phong.rgb[p].x) ++apart;
  }
  EXPECT_GT(apart, ref.px.size() / 10);
}

// Flat: one colour per polygon, constant over it, and the reference's sum
// at its centroid with its face normal (negated for the back faces of the
// double-sided boxes). Was FlatIsTheSumAtEachPolygonsCentroidWithItsFaceNormal,
// whose expectation came from shadePoint, the function the flat pass calls.
TEST(ShadingVariants, FlatIsTheReferenceSumAtEachPolygonsCentroid) {
  const Scene scene = testing::randomLitScene(8, 12);
  reference::RefSettings rs;
  rs.width = 120;
  rs.height = 80;
  rs.variants = {reference::Variant::Flat};
  Expected<Frame> frame = render(scene, reference::librarySettings(rs));
  ASSERT_TRUE(frame.ok());
  const RgbaImage& flat = *frame->image(ShadingVariant::Flat);
  std::map<uint32_t, Vec3> seen;
  for (size_t p = 0; p < frame->gbuffer.pixelCount(); ++p) {
    const uint32_t vis = frame->gbuffer.visibility[p];
    if (!isCovered(vis)) continue;
    auto [it, fresh] = seen.emplace(vis, pixel(flat, p));
    ASSERT_EQ(it->second, pixel(flat, p)) << "primitive " << primitiveOf(vis) << " not constant";
  }
  EXPECT_GT(seen.size(), 20u);
  reference::Tolerances tol;
  tol.min_compared = 0.2;
  reference::compareFrames(*frame, reference::renderReference(scene, rs), tol, "flat");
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

// Toon outlines on boxes in front of a floor: silhouettes against the
// background, depth jumps between surfaces and creases where only the
// normal turns, for several widths and thresholds, against the reference's
// outline rule. Each setting must draw lines of every kind it enables, so
// the thresholds are exercised. Was ToonOutlinesTheSilhouette, which an
// all-black image passed.
TEST(ShadingVariants, ToonOutlinesFollowTheDepthAndNormalThresholds) {
  const Scene scene = testing::randomLitScene(3, 6);
  struct Case {
    int width;
    double depth, normal;
    bool depth_lines, normal_lines;
  };
  for (const Case c : {Case{1, 0.05, 0.5, true, true}, Case{2, 0.3, 0.9, true, true},
                       Case{1, 0.02, -2.0, true, false}, Case{1, 100.0, 0.5, false, true}}) {
    reference::RefSettings rs;
    rs.width = 160;
    rs.height = 90;
    rs.variants = {reference::Variant::Toon};
    rs.outline = {c.width, c.depth, c.normal};
    const std::string what = "outline width " + std::to_string(c.width) + " depth " +
                             std::to_string(c.depth) + " normal " + std::to_string(c.normal);
    Expected<Frame> frame = render(scene, reference::librarySettings(rs));
    ASSERT_TRUE(frame.ok());
    const reference::RefFrame ref = reference::renderReference(scene, rs);
    reference::Tolerances tol;
    tol.max_skipped = 0.15;  // a wide outline is unsure next to every ambiguous pixel
    tol.min_compared = 0.5;
    reference::compareFrames(*frame, ref, tol, what);
    // Why the reference painted each outline pixel: the background, a depth
    // jump, or the normal alone.
    size_t silhouette = 0, depth = 0, normal = 0, lit = 0;
    const int w = rs.width, h = rs.height;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const reference::RefPixel& P = ref.px[size_t(y * w + x)];
        if (!P.covered) continue;
        const reference::D3 rgb = ref.images[0].rgb[size_t(y * w + x)];
        if (rgb != reference::D3(0.0)) {
          ++lit;
          continue;
        }
        bool bg = false, dj = false, nt = false;
        for (int dy = -c.width; dy <= c.width; ++dy) {
          for (int dx = -c.width; dx <= c.width; ++dx) {
            if (std::abs(dx) + std::abs(dy) > c.width || (dx == 0 && dy == 0)) continue;
            if (x + dx < 0 || y + dy < 0 || x + dx >= w || y + dy >= h) continue;
            const reference::RefPixel& Q = ref.px[size_t((y + dy) * w + x + dx)];
            if (!Q.covered) bg = true;
            else if (P.view_depth <= Q.view_depth) {
              if (Q.view_depth - P.view_depth > c.depth * P.view_depth) dj = true;
              else if (glm::dot(P.normal, Q.normal) < c.normal) nt = true;
            }
          }
        }
        silhouette += bg;
        depth += !bg && dj;
        normal += !bg && !dj && nt;
      }
    }
    EXPECT_GT(silhouette, 20u) << what;
    EXPECT_GT(lit, 2000u) << what;
    if (c.depth_lines) EXPECT_GT(depth, 20u) << what;
    else EXPECT_EQ(depth, 0u) << what;
    if (c.normal_lines) EXPECT_GT(normal, 20u) << what;
    else EXPECT_EQ(normal, 0u) << what;
  }
}

}  // namespace
}  // namespace tessera
