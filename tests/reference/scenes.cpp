#include "scenes.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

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

#include <glm/gtc/matrix_transform.hpp>
#include <tessera/gltf.h>

#include "../base64.h"

namespace reference::scenes {

using tessera::Camera;
using tessera::Light;
using tessera::LightType;
using tessera::Mat4;
using tessera::Material;
using tessera::Mesh;
using tessera::Scene;
using tessera::Vec2;
using tessera::Vec3;
using tessera::Vec4;

Mesh sphere(int seg, int rings) {
  Mesh m;
  for (int r = 0; r <= rings; ++r) {
    for (int g = 0; g <= seg; ++g) {
      const double th = 3.14159265358979323846 * r / rings;
      const double ph = 2.0 * 3.14159265358979323846 * g / seg;
      const Vec3 n(float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                   float(-std::sin(th) * std::sin(ph)));
      m.positions.push_back(n);
      m.normals.push_back(n);
      m.texcoords.push_back(Vec2(float(g) / float(seg), float(r) / float(rings)));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int g = 0; g < seg; ++g) {
      const uint32_t a = uint32_t(r * (seg + 1) + g), b = a + uint32_t(seg + 1);
      // Counter-clockwise seen from outside.
      if (r != 0) m.indices.insert(m.indices.end(), {a, b, a + 1});
      if (r != rings - 1) m.indices.insert(m.indices.end(), {a + 1, b, b + 1});
    }
  }
  return m;
}

Mesh grid(int nx, int ny) {
  Mesh m;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const float x = -1.0f + 2.0f * float(i) / float(nx), y = -1.0f + 2.0f * float(j) / float(ny);
      m.positions.push_back(Vec3(x, y, 0));
      m.normals.push_back(Vec3(0, 0, 1));
      m.texcoords.push_back(Vec2((x + 1.0f) / 2.0f, (1.0f - y) / 2.0f));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const uint32_t a = uint32_t(j * (nx + 1) + i), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  }
  return m;
}

Mesh box() {
  Mesh m;
  const Vec3 faces[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Vec3& f : faces) {
    const Vec3 u = std::abs(f.y) > 0.5f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 v = glm::cross(f, u);
    const uint32_t base = uint32_t(m.positions.size());
    for (const Vec2 c : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)}) {
      m.positions.push_back(f + c.x * u + c.y * v);
      m.normals.push_back(f);
      m.texcoords.push_back((c + 1.0f) * 0.5f);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

Mat4 place(Vec3 t, float angle, Vec3 axis, Vec3 s) {
  Mat4 m = glm::translate(Mat4(1.0f), t);
  if (angle != 0.0f) m = glm::rotate(m, angle, glm::normalize(axis));
  return glm::scale(m, s);
}

namespace {
Mat4 lookAt(Vec3 eye, Vec3 target) {
  const glm::dvec3 e(eye), f = glm::normalize(glm::dvec3(target) - e);
  const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0)));
  const glm::dvec3 u = glm::cross(r, f);
  Mat4 m(1.0f);
  m[0] = Vec4(Vec3(r), 0);
  m[1] = Vec4(Vec3(u), 0);
  m[2] = Vec4(Vec3(-f), 0);
  m[3] = Vec4(eye, 1);
  return m;
}
}  // namespace

Camera perspective(Vec3 eye, Vec3 target, float yfov) {
  Camera c;
  c.yfov = yfov;
  c.znear = 0.1f;
  c.camera_to_world = lookAt(eye, target);
  return c;
}

Camera orthographic(Vec3 eye, Vec3 target, float ymag) {
  Camera c;
  c.projection = tessera::ProjectionType::Orthographic;
  c.ymag = ymag;
  c.xmag = ymag;
  c.znear = 0.1f;
  c.zfar = 100.0f;
  c.camera_to_world = lookAt(eye, target);
  return c;
}

std::string pngUri(const std::vector<uint8_t>& rgba, int w, int h) {
  std::vector<uint8_t> png;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<uint8_t>*>(context);
        const auto* bytes = static_cast<const uint8_t*>(data);
        out->insert(out->end(), bytes, bytes + size);
      },
      &png, w, h, 4, rgba.data(), w * 4);
  return "data:image/png;base64," + tessera::base64(png);
}

Loaded loadMaterials(const json& materials, const json& textures, const json& images,
                     const json& samplers, bool with_default) {
  // One triangle per material, so the loader converts each one.
  std::vector<uint8_t> bin(36);
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::memcpy(bin.data(), pos, sizeof(pos));
  json prims = json::array();
  for (size_t i = 0; i < materials.size(); ++i) {
    prims.push_back({{"attributes", {{"POSITION", 0}}}, {"material", i}});
  }
  if (with_default) prims.push_back({{"attributes", {{"POSITION", 0}}}});
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()},
                    {"uri", "data:application/octet-stream;base64," + tessera::base64(bin)}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                      {"min", {0, 0, 0}}, {"max", {1, 1, 0}}}}},
      {"meshes", {{{"primitives", prims}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0},
      {"materials", materials},
  };
  if (!textures.empty()) doc["textures"] = textures;
  if (!images.empty()) doc["images"] = images;
  if (!samplers.empty()) doc["samplers"] = samplers;
  const std::string text = doc.dump();
  tessera::Expected<tessera::LoadedScene> loaded = tessera::loadGltfFromMemory(
      reinterpret_cast<const unsigned char*>(text.data()), text.size(), "materials.gltf", ".");
  if (!loaded.ok()) throw std::runtime_error(loaded.error().message);
  return {loaded->scene.materials, loaded->scene.textures};
}

Light pointLight() {
  Light l;
  l.type = LightType::Point;
  l.position = Vec3(2.5f, 3.0f, 3.0f);
  l.attenuation = Vec3(1.0f, 0.1f, 0.02f);
  l.diffuse = Vec3(0.9f, 0.85f, 0.8f);
  l.specular = Vec3(1.0f);
  l.ambient = Vec3(0.08f);
  return l;
}

Light rangedPointLight() {
  Light l;
  l.type = LightType::Point;
  l.position = Vec3(-2.5f, 1.0f, 2.0f);
  l.attenuation = Vec3(1.0f, 0.0f, 0.3f);
  l.range = 6.0f;
  l.diffuse = Vec3(0.3f, 0.5f, 1.0f);
  l.specular = Vec3(0.6f);
  l.ambient = Vec3(0.05f, 0.0f, 0.1f);
  return l;
}

Light softSpot() {
  Light l;
  l.type = LightType::Spot;
  l.position = Vec3(0.5f, 4.0f, 1.5f);
  l.direction = glm::normalize(Vec3(-0.1f, -1.0f, -0.3f));
  l.inner_cone = 0.25f;
  l.outer_cone = 0.55f;
  l.spot_exponent = 2.0f;
  l.attenuation = Vec3(0.5f, 0.05f, 0.05f);
  l.diffuse = Vec3(1.0f, 0.9f, 0.6f);
  l.specular = Vec3(1.0f);
  l.ambient = Vec3(0.1f, 0.08f, 0.0f);
  return l;
}

Light hardSpot() {
  Light l = softSpot();
  l.position = Vec3(-1.0f, 3.5f, 2.0f);
  l.direction = glm::normalize(Vec3(0.3f, -1.0f, -0.5f));
  l.inner_cone = 0.45f;
  l.outer_cone = 0.45f;
  l.spot_exponent = 0.0f;
  l.diffuse = Vec3(0.5f, 1.0f, 0.5f);
  return l;
}

Light distantLight() {
  Light l;
  l.type = LightType::Distant;
  l.direction = glm::normalize(Vec3(-1.0f, -2.0f, -1.5f));
  l.diffuse = Vec3(0.4f, 0.4f, 0.45f);
  l.specular = Vec3(0.5f);
  l.ambient = Vec3(0.02f);
  return l;
}

Light ambientLight() {
  Light l;
  l.type = LightType::Ambient;
  l.ambient = Vec3(0.04f, 0.05f, 0.06f);
  return l;
}

namespace {
uint32_t addMesh(Scene& s, Mesh m, uint32_t material) {
  m.material = material;
  s.meshes.push_back(std::move(m));
  return uint32_t(s.meshes.size() - 1);
}
}  // namespace

Scene room(bool ortho) {
  Scene s;
  using tessera::phongMaterial;
  s.materials.push_back(phongMaterial({0.8f, 0.3f, 0.2f}, {0.6f, 0.6f, 0.6f}, 32.0f, {0.3f, 0.1f, 0.1f}));
  s.materials.push_back(phongMaterial({0.2f, 0.6f, 0.3f}, {0.3f, 0.3f, 0.3f}, 8.0f, {0.1f, 0.2f, 0.1f},
                                      {0.02f, 0.0f, 0.0f}));
  s.materials.push_back(phongMaterial({0.6f, 0.6f, 0.6f}, {0.2f, 0.2f, 0.2f}, 4.0f, {0.2f, 0.2f, 0.2f}));
  Material panel = phongMaterial({0.3f, 0.4f, 0.9f}, {0.7f, 0.7f, 0.7f}, 16.0f, {0.1f, 0.1f, 0.3f});
  panel.double_sided = true;
  s.materials.push_back(panel);
  s.materials.push_back(phongMaterial({0.9f, 0.8f, 0.2f}, {0.9f, 0.9f, 0.9f}, 64.0f, {0.2f, 0.2f, 0.1f}));

  const uint32_t ball = addMesh(s, sphere(32, 16), 0);
  const uint32_t small = addMesh(s, sphere(16, 8), 4);
  const uint32_t cube = addMesh(s, box(), 1);
  const uint32_t floor = addMesh(s, grid(4, 4), 2);
  const uint32_t wall = addMesh(s, grid(2, 2), 3);
  s.instances.push_back({ball, place({0.0f, 0.0f, 0.0f})});
  // Mirrored (negative determinant): the winding reverses, front stays front.
  s.instances.push_back({small, place({2.0f, -0.45f, 0.8f}, 0.4f, {0, 1, 0}, {-0.55f, 0.55f, 0.55f})});
  s.instances.push_back({cube, place({-2.1f, -0.4f, 0.6f}, 0.6f, {0, 1, 0}, Vec3(0.6f))});
  s.instances.push_back({floor, place({0.0f, -1.0f, 0.0f}, -1.5707963f, {1, 0, 0}, Vec3(5.0f))});
  // The panel faces away from the camera: its back face is what is drawn.
  s.instances.push_back({wall, place({0.8f, 0.6f, -2.2f}, 3.14159265f - 0.5f, {0, 1, 0}, Vec3(1.3f))});
  s.ambient = Vec3(0.03f);
  s.camera = ortho ? orthographic({0.5f, 2.0f, 7.0f}, {0.0f, -0.3f, 0.0f}, 2.6f)
                   : perspective({0.5f, 2.0f, 7.0f}, {0.0f, -0.3f, 0.0f}, 0.75f);
  return s;
}

Scene coarse(bool ortho) {
  Scene s;
  using tessera::phongMaterial;
  s.materials.push_back(phongMaterial({0.7f, 0.5f, 0.3f}, {0.8f, 0.8f, 0.8f}, 24.0f, {0.1f, 0.1f, 0.1f}));
  Material two = phongMaterial({0.3f, 0.6f, 0.8f}, {0.5f, 0.5f, 0.5f}, 12.0f, {0.05f, 0.1f, 0.1f});
  two.double_sided = true;
  s.materials.push_back(two);
  const uint32_t floor = addMesh(s, grid(1, 1), 0);
  const uint32_t panel = addMesh(s, grid(1, 1), 1);
  // A floor stretching far from the camera: affine interpolation of the
  // vertex colours would be visibly wrong under a perspective camera.
  s.instances.push_back({floor, place({0.0f, -1.0f, -6.0f}, -1.5707963f, {1, 0, 0}, {4.0f, 9.0f, 1.0f})});
  s.instances.push_back({panel, place({1.5f, 0.3f, -4.0f}, 2.6f, {0, 1, 0}, Vec3(1.2f))});
  s.ambient = Vec3(0.02f);
  s.camera = ortho ? orthographic({0.0f, 1.0f, 4.0f}, {0.0f, -0.5f, -4.0f}, 3.0f)
                   : perspective({0.0f, 1.0f, 4.0f}, {0.0f, -0.5f, -4.0f}, 0.9f);
  return s;
}

namespace {

// Smooth colour gradients with some structure, so bilinear weights and
// texel positions both matter.
std::vector<uint8_t> pattern(int w, int h, uint32_t seed, bool alpha_holes) {
  std::vector<uint8_t> px(size_t(w) * size_t(h) * 4);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &px[(size_t(y) * size_t(w) + size_t(x)) * 4];
      const uint32_t hsh = (uint32_t(x) * 73856093u) ^ (uint32_t(y) * 19349663u) ^ seed;
      p[0] = uint8_t((x * 255) / std::max(1, w - 1));
      p[1] = uint8_t((y * 255) / std::max(1, h - 1));
      p[2] = uint8_t(hsh % 256u);
      p[3] = alpha_holes ? uint8_t(((x / 2 + y / 2) % 2) ? 255 : 20) : 255;
    }
  }
  return px;
}

}  // namespace

Scene textured(bool ortho) {
  json images = json::array();
  images.push_back({{"uri", pngUri(pattern(8, 8, 1, false), 8, 8)}});      // 0 base colour
  images.push_back({{"uri", pngUri(pattern(8, 8, 2, false), 8, 8)}});      // 1 metallic-roughness
  images.push_back({{"uri", pngUri(pattern(4, 4, 3, false), 4, 4)}});      // 2 emissive
  images.push_back({{"uri", pngUri(pattern(128, 128, 4, false), 128, 128)}});  // 3 minified
  images.push_back({{"uri", pngUri(pattern(8, 8, 5, true), 8, 8)}});       // 4 alpha holes
  json samplers = json::array();
  samplers.push_back(json::object());                                       // 0 defaults
  samplers.push_back({{"magFilter", 9728}, {"minFilter", 9728}});          // 1 NEAREST
  samplers.push_back({{"wrapS", 33071}, {"wrapT", 33648}});                // 2 clamp, mirror
  json textures = json::array();
  textures.push_back({{"source", 0}, {"sampler", 0}});
  textures.push_back({{"source", 1}, {"sampler", 0}});
  textures.push_back({{"source", 2}, {"sampler", 2}});
  textures.push_back({{"source", 0}, {"sampler", 1}});
  textures.push_back({{"source", 3}, {"sampler", 0}});
  textures.push_back({{"source", 4}, {"sampler", 0}});
  json materials = json::array();
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorTexture", {{"index", 0}}},
                         {"baseColorFactor", {0.9, 0.8, 1.0, 1.0}},
                         {"metallicRoughnessTexture", {{"index", 1}}},
                         {"metallicFactor", 0.7},
                         {"roughnessFactor", 0.9}}},
                       {"emissiveTexture", {{"index", 2}}},
                       {"emissiveFactor", {0.2, 0.1, 0.05}}});
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorTexture", {{"index", 3}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}}});
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorTexture", {{"index", 4}}}, {"metallicFactor", 0.2}, {"roughnessFactor", 0.6}}},
                       {"extras", {{"phong", {{"specular", {0.3, 0.3, 0.3}}, {"shininess", 20.0}}}}}});
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorTexture", {{"index", 5}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.7}}},
                       {"alphaMode", "MASK"},
                       {"alphaCutoff", 0.4},
                       {"doubleSided", true}});
  materials.push_back({{"extras", {{"phong", {{"ambient", {0.1, 0.1, 0.1}}, {"diffuse", {0.5, 0.5, 0.5}},
                                               {"specular", {0.2, 0.2, 0.2}}, {"shininess", 10.0},
                                               {"emission", {0, 0, 0}}}}}}});
  Loaded loaded = loadMaterials(materials, textures, images, samplers);
  Scene s;
  s.materials = loaded.materials;
  s.textures = loaded.textures;
  const uint32_t a = addMesh(s, grid(2, 2), 0);
  const uint32_t b = addMesh(s, grid(1, 1), 1);
  const uint32_t c = addMesh(s, grid(1, 1), 2);
  const uint32_t d = addMesh(s, grid(2, 2), 3);
  const uint32_t e = addMesh(s, grid(1, 1), 4);
  // Vertex colours on the masked quad multiply its base colour and alpha.
  for (size_t k = 0; k < s.meshes[d].positions.size(); ++k) {
    s.meshes[d].colors.push_back(Vec4(1.0f, 0.6f + 0.1f * float(k % 4), 0.8f, 0.9f + 0.02f * float(k % 5)));
  }
  s.instances.push_back({a, place({-1.6f, 0.6f, 0.0f}, 0.3f, {0, 1, 0}, Vec3(1.2f))});
  s.instances.push_back({b, place({1.4f, 0.8f, 0.0f}, -0.2f, {1, 0, 0}, Vec3(0.5f))});
  s.instances.push_back({c, place({1.5f, -1.0f, 0.2f}, 0.4f, {0, 1, 0}, {1.0f, 0.6f, 1.0f})});
  s.instances.push_back({d, place({-1.0f, -1.0f, 0.8f}, -0.3f, {0, 1, 0}, Vec3(0.9f))});
  s.instances.push_back({e, place({-1.0f, -1.0f, -0.5f}, 0.0f, {0, 1, 0}, Vec3(1.5f))});
  Light l = pointLight();
  l.position = Vec3(1.0f, 2.0f, 4.0f);
  s.lights.push_back(l);
  s.lights.push_back(distantLight());
  s.ambient = Vec3(0.05f);
  s.camera = ortho ? orthographic({0.0f, 0.0f, 5.0f}, {0.0f, 0.0f, 0.0f}, 2.2f)
                   : perspective({0.0f, 0.0f, 5.0f}, {0.0f, 0.0f, 0.0f}, 0.9f);
  return s;
}

Scene defaults() {
  json materials = json::array();
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorFactor", {0.8, 0.3, 0.2, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.4}}}});
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorFactor", {0.9, 0.7, 0.3, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.3}}}});
  materials.push_back({{"pbrMetallicRoughness",
                        {{"baseColorFactor", {0.3, 0.5, 0.7, 1.0}}, {"metallicFactor", 0.4}, {"roughnessFactor", 0.8}}},
                       {"emissiveFactor", {0.05, 0.0, 0.02}}});
  Loaded loaded = loadMaterials(materials, json::array(), json::array(), json::array(), true);
  Scene s;
  s.materials = loaded.materials;
  const uint32_t ball = addMesh(s, sphere(24, 12), 0);
  const uint32_t metal = addMesh(s, sphere(24, 12), 1);
  const uint32_t cube = addMesh(s, box(), 2);
  const uint32_t floor = addMesh(s, grid(2, 2), 3);  // glTF's default material
  s.instances.push_back({ball, place({-1.2f, 0.0f, 0.0f})});
  s.instances.push_back({metal, place({1.2f, 0.0f, 0.0f}, 0.0f, {0, 1, 0}, Vec3(0.9f))});
  s.instances.push_back({cube, place({0.0f, -0.3f, -1.5f}, 0.7f, {0, 1, 0}, Vec3(0.7f))});
  s.instances.push_back({floor, place({0.0f, -1.0f, 0.0f}, -1.2f, {1, 0, 0}, Vec3(3.0f))});
  return s;
}

}  // namespace reference::scenes
