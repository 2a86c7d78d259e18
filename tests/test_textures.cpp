// Textures, normal maps and alpha cut-outs, end to end: each fixture is a
// glTF file written here (PNG images encoded by stb_image_write), loaded by
// loadGltf and rendered; expected values are computed by hand from the
// texels, never by the renderer's own sampling code.
//
// The fixture: an orthographic camera at z = 1 looking down -Z with
// xmag = ymag = 1 over a W x H image, and a quad covering [-1, 1]^2 at z = 0
// whose UVs run u = s (x + 1) / 2, v = s (1 - y) / 2 (glTF's v grows down the
// image), so pixel (px, py)'s sample sits at u = s (px + 1/2) / W,
// v = s (py + 1/2) / H.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <tessera/gltf.h>
#include <tessera/renderer.h>
#include "scene/texture_sampling.h"
#include "base64.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// An RGBA8 image, row 0 at the top, as a PNG data URI.
std::string pngUri(const std::vector<uint8_t>& rgba, int w, int h) {
  std::vector<uint8_t> png;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<uint8_t>*>(context);
        const auto* bytes = static_cast<const uint8_t*>(data);
        out->insert(out->end(), bytes, bytes + size);
      },
      &png, w, h, 4, rgba.data(), w * 4);
  return "data:image/png;base64," + base64(png);
}

float srgbToLinear(uint8_t code) {
  const float c = float(code) / 255.0f;
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

template <class T>
void append(std::vector<uint8_t>& bytes, const std::vector<T>& values) {
  const size_t at = bytes.size();
  bytes.resize(at + values.size() * sizeof(T));
  std::memcpy(bytes.data() + at, values.data(), values.size() * sizeof(T));
  while (bytes.size() % 4 != 0) bytes.push_back(0);
}

// The glTF document of the fixture. `material` is the quad's material JSON;
// images and samplers are appended by the test. `back` adds an opaque quad
// at z = -1 behind it.
struct Fixture {
  float uv_scale = 1.0f;
  json material = json::object();
  json images = json::array();
  json samplers = json::array();
  json textures = json::array();
  bool back = false;
  bool with_light = false;  // one directional light, l = normalize(1, 0, 1)
  bool colors = false;      // COLOR_0: red at every vertex

  json document() const {
    const float s = uv_scale;
    std::vector<float> pos = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    std::vector<float> uv = {0, s, s, s, s, 0, 0, 0};
    std::vector<float> col = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    std::vector<uint16_t> idx = {0, 1, 2, 0, 2, 3};
    std::vector<float> back_pos = {-2, -2, -1, 2, -2, -1, 2, 2, -1, -2, 2, -1};
    std::vector<uint8_t> bin;
    json views = json::array();
    auto view = [&](auto values) {
      const size_t offset = bin.size();
      append(bin, values);
      views.push_back({{"buffer", 0}, {"byteOffset", offset},
                       {"byteLength", values.size() * sizeof(values[0])}});
      return int(views.size() - 1);
    };
    json accessors = json::array();
    auto accessor = [&](int v, int component, int count, const char* type) {
      accessors.push_back({{"bufferView", v}, {"componentType", component}, {"count", count},
                           {"type", type}});
      return int(accessors.size() - 1);
    };
    const int a_pos = accessor(view(pos), 5126, 4, "VEC3");
    accessors[a_pos]["min"] = {-1, -1, 0};
    accessors[a_pos]["max"] = {1, 1, 0};
    const int a_nrm = accessor(view(nrm), 5126, 4, "VEC3");
    const int a_uv = accessor(view(uv), 5126, 4, "VEC2");
    const int a_col = accessor(view(col), 5126, 4, "VEC4");
    const int a_idx = accessor(view(idx), 5123, 6, "SCALAR");
    const int a_back = accessor(view(back_pos), 5126, 4, "VEC3");
    json attributes = {{"POSITION", a_pos}, {"NORMAL", a_nrm}, {"TEXCOORD_0", a_uv}};
    if (colors) attributes["COLOR_0"] = a_col;
    json front_prim = {{"attributes", attributes}, {"indices", a_idx}, {"material", 0}};
    json back_prim = {{"attributes", {{"POSITION", a_back}, {"NORMAL", a_nrm}}},
                      {"indices", a_idx},
                      {"material", 1}};
    json meshes = json::array();
    meshes.push_back({{"primitives", json::array({front_prim})}});
    meshes.push_back({{"primitives", json::array({back_prim})}});
    json nodes = json::array(
        {{{"camera", 0}, {"translation", {0, 0, 1}}}, {{"mesh", 0}}, {{"mesh", 1}}});
    json scene_nodes = json::array({0, 1});
    if (back) scene_nodes.push_back(2);
    json doc = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", json::array({{{"nodes", scene_nodes}}})},
        {"nodes", nodes},
        {"meshes", meshes},
        {"cameras", json::array({{{"type", "orthographic"},
                                  {"orthographic",
                                   {{"xmag", 1}, {"ymag", 1}, {"znear", 0.5}, {"zfar", 10}}}}})},
        {"materials", json::array({material, {{"pbrMetallicRoughness", {{"metallicFactor", 0}}}}})},
        {"accessors", accessors},
        {"bufferViews", views},
        {"buffers", json::array({{{"byteLength", bin.size()},
                                  {"uri", "data:application/octet-stream;base64," +
                                              base64(bin)}}})}};
    if (!images.empty()) doc["images"] = images;
    if (!samplers.empty()) doc["samplers"] = samplers;
    if (!textures.empty()) doc["textures"] = textures;
    if (with_light) {
      // A rotation of 45 degrees about +Y takes the light's -Z to
      // (-1, 0, -1)/sqrt 2: it shines from +x+z, l = (1, 0, 1)/sqrt 2.
      const double q = std::sin(3.14159265358979323846 / 8.0), w = std::cos(3.14159265358979323846 / 8.0);
      doc["nodes"].push_back({{"rotation", {0, q, 0, w}},
                              {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
      doc["scenes"][0]["nodes"].push_back(int(doc["nodes"].size() - 1));
      doc["extensionsUsed"] = {"KHR_lights_punctual"};
      doc["extensions"] = {{"KHR_lights_punctual",
                            {{"lights", json::array({{{"type", "directional"},
                                                      {"intensity", 1.0}}})}}}};
    }
    return doc;
  }
};

class Textures : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("tessera-textures-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  LoadedScene load(const json& doc, const std::string& name = "fixture.gltf") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << doc.dump();
    Expected<LoadedScene> loaded = loadGltf(p);
    EXPECT_TRUE(loaded.ok()) << (loaded ? "" : loaded.error().message);
    if (!loaded) return {};
    return std::move(*loaded);
  }

  Frame render(const json& doc, int w, int h) {
    LoadedScene loaded = load(doc);
    RenderSettings settings;
    settings.width = w;
    settings.height = h;
    settings.threads = 2;
    settings.tile_size = 16;
    Expected<Frame> frame = tessera::render(loaded.scene, settings);
    EXPECT_TRUE(frame.ok()) << (frame ? "" : frame.error().message);
    return std::move(*frame);
  }

  fs::path dir_;
};

// A W x H texture whose texel (i, j) has red code 20 + 50 i and green code
// 20 + 50 j: every texel is told apart by its position.
std::vector<uint8_t> gradientTexels(int w, int h) {
  std::vector<uint8_t> rgba;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) rgba.insert(rgba.end(), {uint8_t(20 + 50 * i), uint8_t(20 + 50 * j), 0, 255});
  return rgba;
}

json texturedMaterial(int texture = 0) {
  return {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", texture}}}, {"metallicFactor", 0}}}};
}

int wrapped(int i, int n, const std::string& mode) {
  if (mode == "clamp") return std::min(std::max(i, 0), n - 1);
  if (mode == "mirror") {
    const int k = ((i % (2 * n)) + 2 * n) % (2 * n);
    return k < n ? k : 2 * n - 1 - k;
  }
  return ((i % n) + n) % n;
}

TEST_F(Textures, NearestSamplingPicksTheWrappedTexelForEachWrapMode) {
  const struct {
    const char* name;
    int gl;
  } modes[] = {{"repeat", 10497}, {"clamp", 33071}, {"mirror", 33648}};
  for (const auto& mode : modes) {
    SCOPED_TRACE(mode.name);
    Fixture f;
    f.uv_scale = 2.0f;  // 8 pixels over two periods of a 4-texel texture: 1 texel per pixel
    f.images.push_back({{"uri", pngUri(gradientTexels(4, 4), 4, 4)}});
    f.samplers.push_back({{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", mode.gl},
                          {"wrapT", mode.gl}});
    f.textures.push_back({{"source", 0}, {"sampler", 0}});
    f.material = texturedMaterial();
    const Frame frame = render(f.document(), 8, 8);
    const GBuffer& gb = frame.gbuffer;
    for (int py : {0, 3, 5, 7}) {
      for (int px : {0, 2, 4, 6, 7}) {
        const size_t p = gb.index(px, py);
        const int i = wrapped(px, 4, mode.name), j = wrapped(py, 4, mode.name);
        EXPECT_NEAR(gb.kd.x[p], srgbToLinear(uint8_t(20 + 50 * i)), 1e-6f) << px << "," << py;
        EXPECT_NEAR(gb.kd.y[p], srgbToLinear(uint8_t(20 + 50 * j)), 1e-6f) << px << "," << py;
      }
    }
  }
}

TEST_F(Textures, BilinearMagnificationBlendsLinearTexelsAndWrapsAtTheEdge) {
  for (const auto& [name, gl] : {std::pair<std::string, int>{"repeat", 10497}, {"clamp", 33071},
                                 {"mirror", 33648}}) {
    SCOPED_TRACE(name);
    Fixture f;  // 8 pixels over 4 texels: texel coordinate px / 2 - 1/4
    f.images.push_back({{"uri", pngUri(gradientTexels(4, 4), 4, 4)}});
    f.samplers.push_back({{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", gl}, {"wrapT", gl}});
    f.textures.push_back({{"source", 0}, {"sampler", 0}});
    f.material = texturedMaterial();
    const Frame frame = render(f.document(), 8, 8);
    const GBuffer& gb = frame.gbuffer;
    for (int px : {0, 1, 2, 5, 7}) {
      const float t = px / 2.0f - 0.25f;
      const int i0 = int(std::floor(t));
      const float a = t - float(i0);
      // clang 14 cannot capture a structured binding: copy it first.
      const std::string& mode = name;
      auto red = [&](int i) { return srgbToLinear(uint8_t(20 + 50 * wrapped(i, 4, mode))); };
      const float expected = (1 - a) * red(i0) + a * red(i0 + 1);
      EXPECT_NEAR(gb.kd.x[gb.index(px, 3)], expected, 2e-5f) << px;
    }
  }
}

TEST_F(Textures, MinificationUsesTheMipChainAveragedInLinearLight) {
  // A 1-texel black/white checkerboard of 16 x 16 over 8 pixels: two texels
  // per pixel, level 1 (its 2x2 box average) is uniform grey, half linear
  // light. Without mipmaps each pixel picks one black or white texel.
  std::vector<uint8_t> checker;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      const uint8_t c = (i + j) % 2 ? 255 : 0;
      checker.insert(checker.end(), {c, c, c, 255});
    }
  for (const bool mipmaps : {true, false}) {
    SCOPED_TRACE(mipmaps ? "LINEAR_MIPMAP_LINEAR" : "NEAREST");
    Fixture f;
    f.images.push_back({{"uri", pngUri(checker, 16, 16)}});
    f.samplers.push_back({{"magFilter", 9729}, {"minFilter", mipmaps ? 9987 : 9728}});
    f.textures.push_back({{"source", 0}, {"sampler", 0}});
    f.material = texturedMaterial();
    const Frame frame = render(f.document(), 8, 8);
    const GBuffer& gb = frame.gbuffer;
    for (int py = 0; py < 8; ++py) {
      for (int px = 0; px < 8; ++px) {
        const float kd = gb.kd.x[gb.index(px, py)];
        if (mipmaps) {
          EXPECT_NEAR(kd, 0.5f, 0.01f) << px << "," << py;
        } else {
          EXPECT_TRUE(kd == 0.0f || kd == 1.0f) << kd;
        }
      }
    }
  }
}

TEST(TextureMips, ChainHalvesDownToOneTexelAndKeepsAverages) {
  std::vector<uint8_t> rgba(size_t(6) * 3 * 4, 0);
  for (size_t i = 0; i < rgba.size(); i += 4) rgba[i + 3] = 200;
  const Texture t = makeTexture(rgba.data(), 6, 3, ColorSpace::Srgb);
  ASSERT_EQ(t.levels.size(), 3u);  // 6x3, 3x1, 1x1
  EXPECT_EQ(t.levels[1].width, 3);
  EXPECT_EQ(t.levels[1].height, 1);
  EXPECT_EQ(t.levels[2].width, 1);
  EXPECT_EQ(t.level(2)[3], 200);  // alpha averages linearly
  EXPECT_EQ(t.texels.size(), textureBytes(6, 3));
}

TEST_F(Textures, TextureTransformOffsetsScalesAndRotatesUvs) {
  // Offset by half a period on a 2-texel texture swaps the texels.
  Fixture f;
  std::vector<uint8_t> two = {200, 0, 0, 255, 0, 0, 0, 255};
  f.images.push_back({{"uri", pngUri(two, 2, 1)}});
  f.samplers.push_back({{"magFilter", 9728}, {"minFilter", 9728}});
  f.textures.push_back({{"source", 0}, {"sampler", 0}});
  f.material = {{"pbrMetallicRoughness",
                 {{"baseColorTexture",
                   {{"index", 0},
                    {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}}}}}}},
                  {"metallicFactor", 0}}}};
  const Frame frame = render(f.document(), 8, 8);
  const GBuffer& gb = frame.gbuffer;
  EXPECT_EQ(gb.kd.x[gb.index(1, 4)], 0.0f);                // u = 0.19 + 0.5: texel 1
  EXPECT_NEAR(gb.kd.x[gb.index(6, 4)], srgbToLinear(200), 1e-6f);  // u = 0.81 + 0.5: texel 0

  // Rotation by a quarter turn: u' = v, v' = -u (KHR_texture_transform's
  // matrix), so a texture varying along u varies along the image's y.
  TextureRef ref;
  ref.texture = 0;
  ref.transform.rotation = 0.5f * kPi;
  std::vector<std::shared_ptr<const Texture>> textures = {
      std::make_shared<const Texture>(makeTexture(two.data(), 2, 1, ColorSpace::Linear))};
  const TextureSlot slot = makeTextureSlot(ref, textures);
  ASSERT_TRUE(slot.transformed);
  Sampler nearest;
  nearest.mag = Filter::Nearest;
  TextureSlot s = slot;
  s.sampler = nearest;
  EXPECT_NEAR(sampleSlot(s, Vec2(0.9f, 0.25f), Vec2(0), Vec2(0)).r, 200 / 255.0f, 1e-6f);
  EXPECT_EQ(sampleSlot(s, Vec2(0.1f, 0.75f), Vec2(0), Vec2(0)).r, 0.0f);
}

TEST_F(Textures, BaseColourIsFactorTimesTextureTimesVertexColour) {
  Fixture f;
  f.colors = true;  // red vertices
  std::vector<uint8_t> grey = {128, 128, 128, 255};
  f.images.push_back({{"uri", pngUri(grey, 1, 1)}});
  f.textures.push_back({{"source", 0}});
  f.material = {{"pbrMetallicRoughness",
                 {{"baseColorTexture", {{"index", 0}}},
                  {"baseColorFactor", {0.5, 1, 1, 1}},
                  {"metallicFactor", 0}}}};
  const Frame frame = render(f.document(), 8, 8);
  const GBuffer& gb = frame.gbuffer;
  const size_t p = gb.index(3, 3);
  EXPECT_NEAR(gb.kd.x[p], 0.5f * srgbToLinear(128), 1e-6f);
  EXPECT_EQ(gb.kd.y[p], 0.0f);  // COLOR_0 is red
  // ka = B (here, with m = 0, also kd): factor x texture x vertex colour.
  EXPECT_NEAR(gb.ka.x[p], 0.5f * srgbToLinear(128), 1e-6f);
  EXPECT_EQ(gb.ka.y[p], 0.0f);
}

TEST_F(Textures, MetallicRoughnessTextureUsesBlueAndGreen) {
  Fixture f;
  // G = 255 (rough), B = 255 (metal) on the left texel; G = 0, B = 0 on the right.
  std::vector<uint8_t> mr = {0, 255, 255, 255, 0, 0, 0, 255};
  f.images.push_back({{"uri", pngUri(mr, 2, 1)}});
  f.samplers.push_back({{"magFilter", 9728}, {"minFilter", 9728}});
  f.textures.push_back({{"source", 0}, {"sampler", 0}});
  f.material = {{"pbrMetallicRoughness",
                 {{"metallicRoughnessTexture", {{"index", 0}}},
                  {"baseColorFactor", {0.8, 0.4, 0.2, 1}},
                  {"metallicFactor", 1},
                  {"roughnessFactor", 1}}}};
  const Frame frame = render(f.document(), 8, 8);
  const GBuffer& gb = frame.gbuffer;
  const size_t left = gb.index(1, 4), right = gb.index(6, 4);
  // Left: m = 1, rho = 1: kd = 0, ks = B, ka = B (a metal under ambient light
  // is not black), alpha = clamp(0, 1, 2048) = 1.
  EXPECT_EQ(gb.kd.x[left], 0.0f);
  EXPECT_NEAR(gb.ks.x[left], 0.8f, 1e-6f);
  EXPECT_NEAR(gb.ka.x[left], 0.8f, 1e-6f);
  EXPECT_NEAR(gb.ka.y[left], 0.4f, 1e-6f);
  EXPECT_NEAR(gb.ka.z[left], 0.2f, 1e-6f);
  EXPECT_EQ(gb.shininess[left], 1.0f);
  // Right: m = 0, rho = 0: kd = B, ks = 0.04, ka = B, alpha = 2048.
  EXPECT_NEAR(gb.kd.y[right], 0.4f, 1e-6f);
  EXPECT_NEAR(gb.ka.y[right], 0.4f, 1e-6f);
  EXPECT_NEAR(gb.ks.y[right], 0.04f, 1e-6f);
  EXPECT_EQ(gb.shininess[right], 2048.0f);
}

TEST_F(Textures, AmbientOverrideHoldsPerPixelOnATexturedMetal) {
  // The same metal-rough texture; extras.phong.ambient fixes ka everywhere,
  // while kd and ks still follow the texture per pixel.
  Fixture f;
  std::vector<uint8_t> mr = {0, 255, 255, 255, 0, 0, 0, 255};
  f.images.push_back({{"uri", pngUri(mr, 2, 1)}});
  f.samplers.push_back({{"magFilter", 9728}, {"minFilter", 9728}});
  f.textures.push_back({{"source", 0}, {"sampler", 0}});
  f.material = {{"pbrMetallicRoughness",
                 {{"metallicRoughnessTexture", {{"index", 0}}},
                  {"baseColorFactor", {0.8, 0.4, 0.2, 1}},
                  {"metallicFactor", 1},
                  {"roughnessFactor", 1}}},
                {"extras", {{"phong", {{"ambient", {0.1, 0.2, 0.3}}}}}}};
  const Frame frame = render(f.document(), 8, 8);
  const GBuffer& gb = frame.gbuffer;
  for (const size_t p : {gb.index(1, 4), gb.index(6, 4)}) {
    EXPECT_NEAR(gb.ka.x[p], 0.1f, 1e-6f);
    EXPECT_NEAR(gb.ka.y[p], 0.2f, 1e-6f);
    EXPECT_NEAR(gb.ka.z[p], 0.3f, 1e-6f);
  }
  EXPECT_EQ(gb.kd.x[gb.index(1, 4)], 0.0f);           // metal
  EXPECT_NEAR(gb.kd.x[gb.index(6, 4)], 0.8f, 1e-6f);  // dielectric
}

TEST_F(Textures, EmissiveIsFactorTimesStrengthTimesTexture) {
  Fixture f;
  std::vector<uint8_t> e = {255, 128, 0, 255};
  f.images.push_back({{"uri", pngUri(e, 1, 1)}});
  f.textures.push_back({{"source", 0}});
  f.material = {{"emissiveTexture", {{"index", 0}}},
                {"emissiveFactor", {1, 0.5, 1}},
                {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}};
  const Frame frame = render(f.document(), 8, 8);
  const GBuffer& gb = frame.gbuffer;
  const size_t p = gb.index(4, 4);
  EXPECT_NEAR(gb.ke.x[p], 4.0f, 1e-5f);
  EXPECT_NEAR(gb.ke.y[p], 2.0f * srgbToLinear(128), 1e-5f);
  EXPECT_EQ(gb.ke.z[p], 0.0f);
}

TEST_F(Textures, NormalMappedPlaneIsLitByThePerturbedNormal) {
  // A constant tangent-space normal t = (0.6, 0, 0.8), scaled in xy by
  // normalTexture.scale. The quad's tangent is +X (u grows with x) and its
  // bitangent +Y, so the world normal is normalize(0.6 s, 0, 0.8); lit by a
  // white directional light along l = (1, 0, 1)/sqrt 2 with ka = ks = 0 and
  // kd = 1, the pixel is n . l.
  const uint8_t r = uint8_t(std::lround((0.6 + 1) / 2 * 255)), g = 128,
                b = uint8_t(std::lround((0.8 + 1) / 2 * 255));
  const Vec3 decoded = Vec3(r, g, b) / 255.0f * 2.0f - 1.0f;
  for (const float scale : {1.0f, 0.5f}) {
    SCOPED_TRACE(scale);
    Fixture f;
    f.with_light = true;
    std::vector<uint8_t> texel = {r, g, b, 255};
    f.images.push_back({{"uri", pngUri(texel, 1, 1)}});
    f.textures.push_back({{"source", 0}});
    f.material = {{"normalTexture", {{"index", 0}, {"scale", scale}}},
                  {"extras",
                   {{"phong",
                     {{"ambient", {0, 0, 0}}, {"diffuse", {1, 1, 1}}, {"specular", {0, 0, 0}}}}}}};
    const Frame frame = render(f.document(), 8, 8);
    const GBuffer& gb = frame.gbuffer;
    const Vec3 n = glm::normalize(Vec3(decoded.x * scale, decoded.y * scale, decoded.z));
    const Vec3 l = glm::normalize(Vec3(1, 0, 1));
    const size_t p = gb.index(5, 2);
    EXPECT_NEAR(gb.normal.x[p], n.x, 1e-5f);
    EXPECT_NEAR(gb.normal.y[p], n.y, 1e-5f);
    EXPECT_NEAR(gb.normal.z[p], n.z, 1e-5f);
    const RgbaImage& image = *frame.image(ShadingVariant::Phong);
    EXPECT_NEAR(image.r[image.index(5, 2)], glm::dot(n, l), 1e-4f);
    EXPECT_GT(std::fabs(glm::dot(n, l) - glm::dot(Vec3(0, 0, 1), l)), 0.05f);  // it did perturb
  }
}

TEST_F(Textures, MaskCutOutShowsTheBackgroundDepthThroughItsHoles) {
  // Left texel alpha 0, right texel alpha 1, nearest: the left half of the
  // quad is cut away. Behind it, at z = -1 (view depth 2), the back quad.
  std::vector<uint8_t> texels = {255, 255, 255, 0, 255, 255, 255, 255};
  for (const std::string mode : {"MASK", "OPAQUE"}) {
    for (const bool back : {true, false}) {
      SCOPED_TRACE(mode + (back ? " over the back quad" : " alone"));
      Fixture f;
      f.back = back;
      f.images.push_back({{"uri", pngUri(texels, 2, 1)}});
      f.samplers.push_back({{"magFilter", 9728}, {"minFilter", 9728}});
      f.textures.push_back({{"source", 0}, {"sampler", 0}});
      f.material = texturedMaterial();
      f.material["alphaMode"] = mode;
      f.material["alphaCutoff"] = 0.5;
      const Frame frame = render(f.document(), 8, 8);
      const GBuffer& gb = frame.gbuffer;
      for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) {
          const size_t p = gb.index(x, y);
          if (x >= 4 || mode == "OPAQUE") {
            EXPECT_NEAR(gb.view_depth[p], 1.0f, 1e-5f) << x << "," << y;
          } else if (back) {
            EXPECT_NEAR(gb.view_depth[p], 2.0f, 1e-5f) << x << "," << y;
          } else {
            EXPECT_FALSE(isCovered(gb.visibility[p])) << x << "," << y;
            EXPECT_EQ(gb.depth[p], -1.0f);
          }
        }
      }
    }
  }
}

TEST_F(Textures, ImagesAreDecodedOncePerColourSpaceAndShared) {
  Fixture f;
  f.images.push_back({{"uri", pngUri(gradientTexels(4, 4), 4, 4)}});
  f.textures.push_back({{"source", 0}});
  f.textures.push_back({{"source", 0}});  // a second texture of the same image
  f.material = {{"pbrMetallicRoughness",
                 {{"baseColorTexture", {{"index", 0}}},
                  {"metallicRoughnessTexture", {{"index", 1}}}}},
                {"emissiveTexture", {{"index", 1}}}};
  const LoadedScene loaded = load(f.document());
  // baseColor and emissive share the sRGB texture; metal-rough is linear.
  ASSERT_EQ(loaded.scene.textures.size(), 2u);
  const Material& m = loaded.scene.materials[0];
  EXPECT_EQ(m.base_color_texture.texture, m.emissive_texture.texture);
  EXPECT_NE(m.base_color_texture.texture, m.metallic_roughness_texture.texture);
  EXPECT_TRUE(loaded.warnings.empty());
}

TEST_F(Textures, UndecodableImageIsASceneErrorNamingIt) {
  Fixture f;
  f.images.push_back({{"uri", "data:image/png;base64,iVBORw0KGgo="}});  // the signature only
  f.textures.push_back({{"source", 0}});
  f.material = texturedMaterial();
  const fs::path p = dir_ / "broken.gltf";
  std::ofstream(p) << f.document().dump();
  Expected<LoadedScene> loaded = loadGltf(p);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().kind, ErrorKind::Scene);
  EXPECT_NE(loaded.error().message.find("broken.gltf"), std::string::npos);
  EXPECT_NE(loaded.error().message.find("images[0]"), std::string::npos);
}

// A model's textures are decoded and their mip chains made in parallel
// (scene/gltf_materials.cpp, decodeTexturesAhead). Each material slot still
// gets its own image in its own colour space: the chains equal makeTexture
// on the images' known texels, and level 1 (256 x 256, made in row blocks
// on several threads) equals a 2 x 2 box filter computed here.
TEST_F(Textures, TexturesMadeInParallelHoldEachSlotsImage) {
  constexpr int kSide = 512;
  auto pattern = [](int which) {
    std::vector<uint8_t> rgba;
    for (int j = 0; j < kSide; ++j)
      for (int i = 0; i < kSide; ++i) {
        const uint8_t texel[3][4] = {
            {uint8_t(i), uint8_t(j), uint8_t(i ^ j), 255},
            {uint8_t(i * 3 + j), 128, uint8_t(i >> 1), 255},
            {uint8_t(j >> 1), uint8_t(i + j * 5), 64, 200}};
        rgba.insert(rgba.end(), texel[which], texel[which] + 4);
      }
    return rgba;
  };
  const std::vector<uint8_t> images[3] = {pattern(0), pattern(1), pattern(2)};
  Fixture f;
  for (const std::vector<uint8_t>& image : images)
    f.images.push_back({{"uri", pngUri(image, kSide, kSide)}});
  for (int source : {0, 1, 2, 0}) f.textures.push_back({{"source", source}});
  f.material = {{"pbrMetallicRoughness",
                 {{"baseColorTexture", {{"index", 0}}},
                  {"metallicRoughnessTexture", {{"index", 1}}}}},
                {"emissiveTexture", {{"index", 2}}},
                {"normalTexture", {{"index", 3}}}};
  const LoadedScene loaded = load(f.document());
  ASSERT_EQ(loaded.scene.textures.size(), 4u);
  const Material& m = loaded.scene.materials[0];
  const struct {
    const TextureRef& ref;
    int image;
    ColorSpace space;
  } slots[] = {{m.base_color_texture, 0, ColorSpace::Srgb},
               {m.metallic_roughness_texture, 1, ColorSpace::Linear},
               {m.emissive_texture, 2, ColorSpace::Srgb},
               {m.normal_texture, 0, ColorSpace::Linear}};
  for (const auto& slot : slots) {
    SCOPED_TRACE("image " + std::to_string(slot.image));
    ASSERT_TRUE(slot.ref.valid());
    const Texture& got = *loaded.scene.textures[size_t(slot.ref.texture)];
    const Texture want = makeTexture(images[slot.image].data(), kSide, kSide, slot.space);
    EXPECT_EQ(got.color_space, slot.space);
    ASSERT_EQ(got.levels.size(), want.levels.size());
    EXPECT_TRUE(got.texels == want.texels);
    // Level 1 by hand: the mean of each 2 x 2 block, sRGB colour in linear
    // light (the decode of SCENES.md, the encode's inverse), rounded.
    const std::vector<uint8_t>& top = images[slot.image];
    const uint8_t* level1 = got.level(1);
    size_t wrong = 0;
    for (int y = 0; y < kSide / 2; ++y)
      for (int x = 0; x < kSide / 2; ++x)
        for (int c = 0; c < 4; ++c) {
          float sum = 0.0f;
          for (const auto& [dx, dy] : {std::pair{0, 0}, {1, 0}, {0, 1}, {1, 1}}) {
            const uint8_t q = top[(size_t(2 * y + dy) * kSide + size_t(2 * x + dx)) * 4 + c];
            sum += slot.space == ColorSpace::Srgb && c < 3 ? srgbToLinear(q) : float(q) / 255.0f;
          }
          float mean = 0.25f * sum;
          if (slot.space == ColorSpace::Srgb && c < 3)
            mean = mean <= 0.0031308f ? 12.92f * mean
                                      : 1.055f * std::pow(mean, 1.0f / 2.4f) - 0.055f;
          const long code = std::clamp(std::lround(mean * 255.0f), 0L, 255L);
          wrong += level1[(size_t(y) * (kSide / 2) + size_t(x)) * 4 + c] != code;
        }
    EXPECT_EQ(wrong, 0u);
  }
}

// With every image decoded ahead, a load that fails still names the image a
// material-by-material load meets first: baseColorTexture (images[1]) before
// metallicRoughnessTexture (images[0]), both undecodable past their headers.
TEST_F(Textures, TheFirstUndecodableImageInMaterialOrderIsTheOneNamed) {
  std::vector<uint8_t> png;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<uint8_t>*>(context);
        out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
      },
      &png, 64, 64, 4, gradientTexels(64, 64).data(), 64 * 4);
  png.resize(60);  // the signature, IHDR (64 x 64) and the start of IDAT
  const std::string truncated = "data:image/png;base64," + base64(png);
  Fixture f;
  f.images.push_back({{"uri", truncated}});
  f.images.push_back({{"uri", truncated}});
  f.textures.push_back({{"source", 1}});
  f.textures.push_back({{"source", 0}});
  f.material = {{"pbrMetallicRoughness",
                 {{"baseColorTexture", {{"index", 0}}},
                  {"metallicRoughnessTexture", {{"index", 1}}}}}};
  const fs::path p = dir_ / "truncated.gltf";
  std::ofstream(p) << f.document().dump();
  Expected<LoadedScene> loaded = loadGltf(p);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().kind, ErrorKind::Scene);
  EXPECT_NE(loaded.error().message.find("images[1] could not be decoded"), std::string::npos)
      << loaded.error().message;
}

TEST_F(Textures, BlendIsDrawnOpaqueWithAWarning) {
  Fixture f;
  f.material = {{"alphaMode", "BLEND"}};
  const LoadedScene loaded = load(f.document());
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_NE(loaded.warnings[0].find("BLEND"), std::string::npos);
}

}  // namespace
}  // namespace tessera
