// The G-buffer's material plane and table (include/tessera/gbuffer.h): a
// frame without textures or vertex colours keeps each pixel's material
// index and the materials' coefficients instead of 52 bytes of
// coefficients per pixel. Everything that reads the coefficients must see
// exactly what the per-pixel planes (RasterSettings::per_pixel_coefficients)
// hold: the accessor, the expanded planes, the lighting pass on every path,
// the albedo AOV; and the renderer must keep the planes where coefficients
// vary within a material.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>

#include <tessera/output.h>
#include <tessera/renderer.h>

#include "core/isa.h"
#include "frame_equality.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "lighting/lighting_pass.h"
#include "lighting_fixtures.h"
#include "render/frame_budget.h"
#include "temp_dir_test.h"

namespace tessera {
namespace {

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(const Vec3& a, const Vec3& b) {
  return sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z);
}
bool sameCoefficients(const SurfaceCoefficients& a, const SurfaceCoefficients& b) {
  return sameBits(a.ka, b.ka) && sameBits(a.kd, b.kd) && sameBits(a.ks, b.ks) &&
         sameBits(a.ke, b.ke) && sameBits(a.shininess, b.shininess);
}

// One scene (four materials, one double-sided: boxes whose edges put two
// materials in one SIMD vector), its geometry and G-buffers drawn with the
// material table and with the per-pixel planes.
struct TwoWays {
  testing::LitScene lit;
  FrameGeometry geometry;
  GBuffer table, planes;
};

TwoWays drawBothWays(uint32_t seed, int lights) {
  TwoWays t{testing::rasterize(testing::randomLitScene(seed, lights), 131, 77), {}, {}, {}};
  Expected<FrameGeometry> g = buildFrameGeometry(t.lit.scene, t.lit.camera);
  EXPECT_TRUE(bool(g));
  t.geometry = std::move(*g);
  RasterSettings s;
  renderGBuffer(t.geometry, t.lit.camera, s, t.table);
  s.per_pixel_coefficients = true;
  renderGBuffer(t.geometry, t.lit.camera, s, t.planes);
  return t;
}

TEST(GBufferMaterials, AnUntexturedFrameKeepsTheTableAndThePlanesAgreeWithIt) {
  const TwoWays t = drawBothWays(3, 4);
  const GBuffer& a = t.table;
  const GBuffer& b = t.planes;
  ASSERT_FALSE(a.hasPerPixelCoefficients());
  ASSERT_TRUE(b.hasPerPixelCoefficients());
  EXPECT_TRUE(a.ka.x.empty() && a.kd.x.empty() && a.ks.x.empty() && a.ke.x.empty() &&
              a.shininess.empty());
  ASSERT_EQ(a.material_coefficients.size(), t.lit.scene.materials.size());
  size_t covered = 0, materials_seen = 0;
  std::vector<bool> seen(t.lit.scene.materials.size(), false);
  for (size_t i = 0; i < a.pixelCount(); ++i) {
    ASSERT_EQ(a.visibility[i], b.visibility[i]) << i;
    ASSERT_EQ(a.material[i], b.material[i]) << i;
    if (!isCovered(a.visibility[i])) {
      ASSERT_EQ(a.material[i], kNoMaterial) << i;
      ASSERT_TRUE(sameCoefficients(a.coefficients(i), SurfaceCoefficients{})) << i;
      continue;
    }
    ++covered;
    // The primitive's own material, from the frame's primitive table.
    const uint32_t m = t.geometry.material[primitiveOf(a.visibility[i])];
    ASSERT_EQ(a.material[i], m) << i;
    if (!seen[m]) ++materials_seen;
    seen[m] = true;
    const Material& mat = t.lit.scene.materials[m];
    const SurfaceCoefficients want{mat.ambient, mat.diffuse, mat.specular, mat.emission,
                                   mat.shininess};
    ASSERT_TRUE(sameCoefficients(a.coefficients(i), want)) << i;
    ASSERT_TRUE(sameCoefficients(b.coefficients(i), want)) << i;
  }
  EXPECT_GT(covered, a.pixelCount() / 4);
  EXPECT_EQ(materials_seen, t.lit.scene.materials.size());
  // The expanded planes are the per-pixel planes, bit for bit.
  for (const auto& [got, want] :
       {std::pair{a.ambientPlane(), b.ka}, std::pair{a.diffusePlane(), b.kd},
        std::pair{a.specularPlane(), b.ks}, std::pair{a.emissionPlane(), b.ke}}) {
    EXPECT_TRUE(samePlane(got.x, want.x) && samePlane(got.y, want.y) && samePlane(got.z, want.z));
  }
  EXPECT_TRUE(samePlane(a.shininessPlane(), b.shininess));
  EXPECT_TRUE(samePlane(b.diffusePlane().y, b.kd.y));  // a copy where the planes exist
}

// Every lighting path (the reference and each SIMD kernel), Phong and
// Blinn-Phong, with and without culling: the table's G-buffer lights to the
// same bits as the planes'.
TEST(GBufferMaterials, LightingFromTheTableEqualsLightingFromThePlanes) {
  for (int lights : {1, 30}) {
    const TwoWays t = drawBothWays(11 + uint32_t(lights), lights);
    const LightSet set = prepareLights(t.lit.scene.lights, t.lit.scene.ambient, AmbientMode::Seed);
    std::vector<std::pair<LightingPath, KernelIsa>> paths = {
        {LightingPath::Reference, KernelIsa::Scalar}, {LightingPath::Simd, KernelIsa::Scalar}};
    for (KernelIsa isa : {KernelIsa::Avx2, KernelIsa::Avx512})
      if (isaAvailable(isa)) paths.push_back({LightingPath::Simd, isa});
    for (const auto& [path, isa] : paths) {
      for (SpecularModel specular : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
        SCOPED_TRACE(std::to_string(lights) + " lights, " +
                     (path == LightingPath::Reference ? std::string("reference") : std::string(isaName(isa))) +
                     (specular == SpecularModel::Phong ? ", phong" : ", blinn"));
        LightingOptions o;
        o.path = path;
        o.isa = isa;
        ShadingSettings settings;
        settings.specular = specular;
        RgbaImage from_table, from_planes;
        Plane<float> count_table, count_planes;
        shadeGBuffer(t.table, t.lit.camera, set, settings, o, from_table, &count_table);
        shadeGBuffer(t.planes, t.lit.camera, set, settings, o, from_planes, &count_planes);
        EXPECT_TRUE(samePlane(from_table.r, from_planes.r));
        EXPECT_TRUE(samePlane(from_table.g, from_planes.g));
        EXPECT_TRUE(samePlane(from_table.b, from_planes.b));
        EXPECT_TRUE(samePlane(from_table.a, from_planes.a));
        EXPECT_TRUE(samePlane(count_table, count_planes));
        size_t lit = 0;
        for (size_t i = 0; i < from_table.r.size(); ++i) lit += from_table.r[i] > 0.0f;
        EXPECT_GT(lit, from_table.r.size() / 10);
      }
    }
  }
}

Scene texturedOrColouredScene(bool textured) {
  Scene s = testing::randomLitScene(5, 2);
  if (textured) {
    const uint8_t rgba[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
    s.textures.push_back(
        std::make_shared<const Texture>(makeTexture(rgba, 2, 2, ColorSpace::Srgb, "checker")));
    for (Material& m : s.materials) m.base_color_texture.texture = 0;
    for (Mesh& m : s.meshes) {
      m.texcoords.resize(m.positions.size());
      for (size_t v = 0; v < m.positions.size(); ++v)
        m.texcoords[v] = Vec2(m.positions[v].x, m.positions[v].y) * 0.5f;
    }
  } else {
    for (Mesh& m : s.meshes) m.colors.assign(m.positions.size(), Vec4(0.5f, 1.0f, 1.0f, 1.0f));
  }
  return s;
}

// Textures or vertex colours: the renderer fills the planes (what the
// coefficients are there is test_textures.cpp's); without them it does not,
// and the frame's large buffers shrink by the planes' 52 bytes a pixel.
TEST(GBufferMaterials, TheRendererKeepsThePlanesOnlyWhereCoefficientsVary) {
  RenderSettings settings;
  settings.width = 96;
  settings.height = 64;
  Renderer renderer(2);
  Frame plain, textured, coloured;
  ASSERT_TRUE(renderer.render(testing::randomLitScene(5, 2), settings, plain).ok());
  EXPECT_FALSE(plain.gbuffer.hasPerPixelCoefficients());
  const Status t = renderer.render(texturedOrColouredScene(true), settings, textured);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_TRUE(textured.gbuffer.hasPerPixelCoefficients());
  ASSERT_TRUE(renderer.render(texturedOrColouredScene(false), settings, coloured).ok());
  EXPECT_TRUE(coloured.gbuffer.hasPerPixelCoefficients());
  // One renderer, one frame, alternating: the planes come and go, and the
  // frame equals a fresh one each time.
  Frame reused;
  for (bool with_colours : {false, true, false}) {
    const Scene scene = with_colours ? texturedOrColouredScene(false) : testing::randomLitScene(5, 2);
    ASSERT_TRUE(renderer.render(scene, settings, reused).ok());
    EXPECT_EQ(reused.gbuffer.hasPerPixelCoefficients(), with_colours);
    expectSameFrame(reused, with_colours ? coloured : plain,
                    with_colours ? "reused, vertex colours" : "reused, plain");
  }
}

// RenderSettings::per_pixel_coefficients: the renderer fills the planes on
// an untextured scene too, each pixel's its material's (the table frame's
// expanded planes, bit for bit), the images do not change, and the memory
// estimate counts the planes' bytes.
TEST(GBufferMaterials, TheRendererFillsThePlanesWhenAsked) {
  const Scene scene = testing::randomLitScene(6, 3);
  RenderSettings table_settings;
  table_settings.width = 96;
  table_settings.height = 64;
  RenderSettings planes_settings = table_settings;
  planes_settings.per_pixel_coefficients = true;
  Renderer renderer(2);
  Frame table, planes;
  ASSERT_TRUE(renderer.render(scene, table_settings, table).ok());
  ASSERT_TRUE(renderer.render(scene, planes_settings, planes).ok());
  ASSERT_FALSE(table.gbuffer.hasPerPixelCoefficients());
  ASSERT_TRUE(planes.gbuffer.hasPerPixelCoefficients());
  const GBuffer& a = table.gbuffer;
  const GBuffer& b = planes.gbuffer;
  EXPECT_TRUE(samePlane(a.material, b.material));
  for (const auto& [got, want] :
       {std::pair{a.ambientPlane(), b.ka}, std::pair{a.diffusePlane(), b.kd},
        std::pair{a.specularPlane(), b.ks}, std::pair{a.emissionPlane(), b.ke}}) {
    EXPECT_TRUE(samePlane(got.x, want.x) && samePlane(got.y, want.y) && samePlane(got.z, want.z));
  }
  EXPECT_TRUE(samePlane(a.shininessPlane(), b.shininess));
  ASSERT_EQ(table.images.size(), 1u);
  ASSERT_EQ(planes.images.size(), 1u);
  const RgbaImage& ia = table.images[0].image;
  const RgbaImage& ib = planes.images[0].image;
  EXPECT_TRUE(samePlane(ia.r, ib.r) && samePlane(ia.g, ib.g) && samePlane(ia.b, ib.b) &&
              samePlane(ia.a, ib.a));

  // The planes' 52 bytes a pixel, in the estimate: a budget that holds the
  // table's frame and not one byte more refuses the planes' frame.
  FrameSize size;
  size.width = 96;
  size.height = 64;
  size.triangles = 1;
  size.instanced_vertices = 3;
  const uint64_t table_bytes = estimateFrame(size).total();
  size.per_pixel_coefficients = true;
  EXPECT_EQ(estimateFrame(size).total() - table_bytes,
            uint64_t(96) * 64 * GBuffer::kCoefficientBytesPerPixel);
  Scene one = testing::randomLitScene(1, 1);
  RenderSettings tight = table_settings;
  tight.width = 640;  // the pixels dominate the estimate
  tight.height = 480;
  FrameSize exact;
  exact.width = 640;
  exact.height = 480;
  for (const MeshInstance& inst : one.instances) {
    exact.instanced_vertices += one.meshes[inst.mesh].positions.size();
    exact.triangles += one.meshes[inst.mesh].triangleCount();
  }
  exact.lights = one.lights.size() + 1;
  tight.memory_budget = estimateFrame(exact).total();
  EXPECT_TRUE(checkFrameBudget(one, tight, "one.gltf").ok());
  tight.per_pixel_coefficients = true;
  const Status over = checkFrameBudget(one, tight, "one.gltf");
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().kind, ErrorKind::Resource);
}

// The albedo AOV of a frame drawn with the table holds each pixel's kd, as
// the per-pixel plane would: read back from the EXR, channel by channel.
class GBufferMaterialsFiles : public TempDirTest {};

TEST_F(GBufferMaterialsFiles, TheAlbedoAovExpandsTheTable) {
  const TwoWays t = drawBothWays(7, 3);
  RgbaImage beauty;
  beauty.reset(t.table.width, t.table.height);
  const std::filesystem::path path = dir_ / "albedo.exr";
  ASSERT_TRUE(writeFrameExr(path, beauty, t.table, {Aov::Albedo}).ok());
  Expected<ExrImage> back = readExr(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  const Plane<float>* want[3] = {&t.planes.kd.x, &t.planes.kd.y, &t.planes.kd.z};
  int found = 0;
  for (const ExrChannelPixels& c : back->channels) {
    const int k = c.name == "albedo.R" ? 0 : c.name == "albedo.G" ? 1 : c.name == "albedo.B" ? 2 : -1;
    if (k < 0) continue;
    ++found;
    ASSERT_EQ(c.bytes.size(), want[k]->size() * sizeof(float)) << c.name;
    EXPECT_EQ(std::memcmp(c.bytes.data(), want[k]->data(), c.bytes.size()), 0) << c.name;
  }
  EXPECT_EQ(found, 3);
}

}  // namespace
}  // namespace tessera
