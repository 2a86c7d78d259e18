// Whole-pipeline checks against closed form: a plane in front of the camera,
// lit by one light, must match SHADING.md's sum evaluated by hand here, and
// its G-buffer must match the analytic ray-plane intersection.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/renderer.h>
#include <tessera/scene.h>

namespace tessera {
namespace {

constexpr int kWidth = 160, kHeight = 120;
constexpr double kYfov = 60.0 * 3.14159265358979323846 / 180.0;

// A 40 x 40 quad in the plane through `centre` with unit normal `normal`,
// counter-clockwise seen from the side the normal points to.
Mesh quad(const Vec3& centre, const Vec3& normal) {
  const Vec3 t = glm::normalize(glm::cross(std::abs(normal.y) < 0.9f ? Vec3(0, 1, 0)
                                                                      : Vec3(1, 0, 0),
                                           normal));
  const Vec3 b = glm::cross(normal, t);
  Mesh m;
  const float h = 20.0f;
  m.positions = {centre - h * t - h * b, centre + h * t - h * b, centre + h * t + h * b,
                 centre - h * t + h * b};
  m.normals.assign(4, normal);
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

Material testMaterial() {
  Material m;
  m.ambient = Vec3(0.1f, 0.2f, 0.3f);
  m.diffuse = Vec3(0.8f, 0.6f, 0.4f);
  m.specular = Vec3(0.5f, 0.4f, 0.3f);
  m.emission = Vec3(0.01f, 0.02f, 0.03f);
  m.shininess = 16.0f;
  return m;
}

Scene planeScene(const Vec3& centre, const Vec3& normal, const Light& light) {
  Scene s;
  s.meshes.push_back(quad(centre, normal));
  s.materials.push_back(testMaterial());
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  s.lights.push_back(light);
  s.ambient = Vec3(0.05f, 0.04f, 0.03f);
  Camera c;
  c.yfov = float(kYfov);
  c.znear = 0.1f;
  c.zfar = 100.0f;
  s.camera = c;  // at the origin looking down -Z
  return s;
}

// The primary ray's direction through pixel centre (x, y), camera at the origin.
glm::dvec3 rayDirection(int x, int y) {
  const double t = std::tan(kYfov / 2.0), aspect = double(kWidth) / kHeight;
  const double nx = 2.0 * (x + 0.5) / kWidth - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / kHeight;
  return glm::normalize(glm::dvec3(nx * t * aspect, ny * t, -1.0));
}

// Where the ray from the origin meets the plane (c, n).
glm::dvec3 hitPlane(int x, int y, const Vec3& c, const Vec3& n) {
  const glm::dvec3 d = rayDirection(x, y);
  const double t = glm::dot(glm::dvec3(c), glm::dvec3(n)) / glm::dot(d, glm::dvec3(n));
  return t * d;
}

// SHADING.md's sum written out for one light, in double.
glm::dvec3 expectedColour(const glm::dvec3& p, const glm::dvec3& n, const Light& light,
                          const glm::dvec3& scene_ambient, bool blinn) {
  const Material m = testMaterial();
  const glm::dvec3 ka(m.ambient), kd(m.diffuse), ks(m.specular), ke(m.emission);
  const glm::dvec3 v = glm::normalize(-p);
  glm::dvec3 l;
  double weight = 1.0;
  if (light.type == LightType::Distant) {
    l = -glm::normalize(glm::dvec3(light.direction));
  } else {
    const glm::dvec3 q(light.position);
    const double d = glm::length(q - p);
    l = (q - p) / d;
    const glm::dvec3 abc(light.attenuation);
    weight = 1.0 / (abc.x + abc.y * d + abc.z * d * d);
    if (std::isfinite(light.range)) {
      const double w = std::clamp(1.0 - std::pow(d / light.range, 4.0), 0.0, 1.0);
      weight *= w * w;
    }
    if (light.type == LightType::Spot) {
      const double cos_t = glm::dot(-l, glm::normalize(glm::dvec3(light.direction)));
      const double ci = std::cos(double(light.inner_cone)), co = std::cos(double(light.outer_cone));
      const double cone = std::pow(std::clamp((cos_t - co) / (ci - co), 0.0, 1.0), 2.0);
      weight *= cone * std::pow(std::max(cos_t, 0.0), double(light.spot_exponent));
    }
  }
  const double ln = glm::dot(l, n);
  double diffuse = std::max(ln, 0.0), specular = 0.0;
  if (ln > 0.0) {
    if (blinn) {
      const glm::dvec3 h = glm::normalize(l + v);
      specular = std::pow(std::max(glm::dot(n, h), 0.0), 4.0 * m.shininess);
    } else {
      const glm::dvec3 r = 2.0 * ln * n - l;
      specular = std::pow(std::max(glm::dot(r, v), 0.0), double(m.shininess));
    }
  }
  // Seed ambient: the light's La is unattenuated and adds to the scene's.
  return ke + ka * (scene_ambient + glm::dvec3(light.ambient)) +
         weight * (kd * glm::dvec3(light.diffuse) * diffuse +
                   ks * glm::dvec3(light.specular) * specular);
}

struct Case {
  const char* name;
  Vec3 centre, normal;
  Light light;
  bool blinn;
};

std::vector<Case> cases() {
  Light point;
  point.type = LightType::Point;
  point.position = Vec3(1.0f, 0.5f, -3.0f);
  point.attenuation = Vec3(1.0f, 0.1f, 0.05f);
  point.ambient = Vec3(0.02f);
  point.diffuse = Vec3(1.0f, 0.9f, 0.8f);
  point.specular = Vec3(0.7f, 0.8f, 0.9f);

  Light ranged = point;
  ranged.range = 4.5f;

  Light spot = point;
  spot.type = LightType::Spot;
  spot.position = Vec3(0.0f, 1.0f, -2.0f);
  spot.direction = glm::normalize(Vec3(0.1f, -0.3f, -1.0f));
  spot.inner_cone = 0.2f;
  spot.outer_cone = 0.5f;
  spot.spot_exponent = 2.0f;

  Light distant;
  distant.type = LightType::Distant;
  distant.direction = glm::normalize(Vec3(-0.3f, -0.4f, -1.0f));
  distant.diffuse = Vec3(0.9f, 0.8f, 0.7f);
  distant.specular = Vec3(1.0f);

  const Vec3 facing(0, 0, 1), tilted = glm::normalize(Vec3(0.3f, 0.2f, 1.0f));
  return {
      {"PointFacing", Vec3(0, 0, -5), facing, point, false},
      {"PointTiltedBlinn", Vec3(0, 0, -6), tilted, point, true},
      {"PointWithRange", Vec3(0, 0, -5), facing, ranged, false},
      {"SpotFacing", Vec3(0, 0, -5), facing, spot, false},
      {"SpotTiltedBlinn", Vec3(0, 0, -6), tilted, spot, true},
      {"DistantFacing", Vec3(0, 0, -5), facing, distant, false},
      {"DistantTilted", Vec3(0, 0, -6), tilted, distant, false},
  };
}

// Pixels spread over the image, including the centre and near the corners.
const int kPixels[][2] = {{80, 60}, {10, 10}, {150, 110}, {100, 40}, {33, 77}, {121, 13},
                          {64, 90}, {79, 59}, {5, 115}};

TEST(RenderClosedForm, LitPlaneMatchesShadingSumAtChosenPixels) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    RenderSettings settings;
    settings.width = kWidth;
    settings.height = kHeight;
    settings.threads = 2;
    if (c.blinn) settings.shading.specular = SpecularModel::BlinnPhong;
    Expected<Frame> frame = render(planeScene(c.centre, c.normal, c.light), settings);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    const RgbaImage& img = *frame->image(ShadingVariant::Phong);
    for (const auto& px : kPixels) {
      const glm::dvec3 p = hitPlane(px[0], px[1], c.centre, c.normal);
      const glm::dvec3 e = expectedColour(p, glm::dvec3(c.normal), c.light,
                                          glm::dvec3(0.05, 0.04, 0.03), c.blinn);
      const size_t i = img.index(px[0], px[1]);
      const double got[3] = {img.r[i], img.g[i], img.b[i]};
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(got[ch], e[ch], 1e-4 * std::max(std::abs(e[ch]), 1e-3))
            << "pixel " << px[0] << "," << px[1] << " channel " << ch;
      }
      EXPECT_EQ(img.a[i], 1.0f);
    }
  }
}

TEST(RenderClosedForm, GBufferMatchesRayPlaneIntersection) {
  const Vec3 centre(0.5f, -0.2f, -7.0f), normal = glm::normalize(Vec3(0.3f, 0.2f, 1.0f));
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  Expected<Frame> frame = render(planeScene(centre, normal, cases()[0].light), settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  const GBuffer& gb = frame->gbuffer;
  for (const auto& px : kPixels) {
    const glm::dvec3 p = hitPlane(px[0], px[1], centre, normal);
    const size_t i = gb.index(px[0], px[1]);
    ASSERT_TRUE(isCovered(gb.visibility[i]));
    // Within 2e-6 of the view distance: the README's 1e-6 plus the float
    // corners of the plane's quad. (Was 1e-4.)
    EXPECT_NEAR(gb.view_depth[i], -p.z, 2e-6 * -p.z);  // camera looks down -Z
    const Vec3 got = gb.position.get(i);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], p[a], 2e-6 * glm::length(p));
    const Vec3 n = gb.normal.get(i);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(n[a], normal[a], 1e-6);
    EXPECT_EQ(gb.coefficients(i).kd, testMaterial().diffuse);
  }
}

TEST(RenderClosedForm, BackgroundIsEmptyWithInfiniteDepthAndZeroAlpha) {
  // A small quad far to the side leaves most pixels empty.
  Scene s = planeScene(Vec3(0, 0, -5), Vec3(0, 0, 1), cases()[0].light);
  for (Vec3& p : s.meshes[0].positions) p = p * 0.01f + Vec3(2.0f, 0.0f, -5.0f);
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  Expected<Frame> frame = render(s, settings);
  ASSERT_TRUE(frame.ok());
  const size_t i = frame->gbuffer.index(0, 0);
  EXPECT_FALSE(isCovered(frame->gbuffer.visibility[i]));
  EXPECT_TRUE(std::isinf(frame->gbuffer.view_depth[i]));
  const RgbaImage& img = *frame->image(ShadingVariant::Phong);
  EXPECT_EQ(img.r[i], 0.0f);
  EXPECT_EQ(img.a[i], 0.0f);
}

TEST(RenderClosedForm, FrameOverTheMemoryBudgetIsAResourceErrorBeforeAllocating) {
  RenderSettings settings;
  settings.width = 16384;
  settings.height = 16384;  // 88 B/pixel G-buffer alone: 22 GiB
  settings.memory_budget = uint64_t(1) << 30;
  Expected<Frame> frame = render(planeScene(Vec3(0, 0, -5), Vec3(0, 0, 1), cases()[0].light),
                                 settings);
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.error().kind, ErrorKind::Resource);
  EXPECT_NE(frame.error().message.find("memory budget"), std::string::npos)
      << frame.error().message;
}

}  // namespace
}  // namespace tessera
