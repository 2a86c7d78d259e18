// Generated scenes for the whole-frame comparisons: small enough to trace
// by brute force, rich enough to reach every term. Geometry and lights are
// built in code; materials that use the metallic-roughness mapping (and
// every texture) go through the glTF loader, as a file's would, so the
// coefficients the renderer stores are the loader's and the reference
// derives its own from the factors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tessera/scene.h>

namespace reference::scenes {

using json = nlohmann::json;

// Meshes: a UV sphere (unit radius, analytic normals, uv = (lon, lat)), a
// quad grid on [-1, 1]^2 at z = 0 facing +Z (u = (x + 1) / 2, v = (1 - y) / 2),
// and a unit box of six faces.
tessera::Mesh sphere(int segments, int rings);
tessera::Mesh grid(int nx, int ny);
tessera::Mesh box();

// A placement: translate * rotate(angle about axis) * scale.
tessera::Mat4 place(tessera::Vec3 t, float angle = 0, tessera::Vec3 axis = {0, 1, 0},
                    tessera::Vec3 s = tessera::Vec3(1.0f));

tessera::Camera perspective(tessera::Vec3 eye, tessera::Vec3 target, float yfov);
tessera::Camera orthographic(tessera::Vec3 eye, tessera::Vec3 target, float ymag);

// An RGBA8 image as a PNG data URI.
std::string pngUri(const std::vector<uint8_t>& rgba, int w, int h);

// glTF `materials` (and `textures`, `images`, `samplers`) loaded through
// loadGltfFromMemory: returns materials in order (plus glTF's default
// material last when with_default) and the textures they name.
struct Loaded {
  std::vector<tessera::Material> materials;
  std::vector<std::shared_ptr<const tessera::Texture>> textures;
};
Loaded loadMaterials(const json& materials, const json& textures = json::array(),
                     const json& images = json::array(), const json& samplers = json::array(),
                     bool with_default = false);

// The lights the comparisons combine.
tessera::Light pointLight();         // attenuated (1, 0.1, 0.02), no range, La = 0.08
tessera::Light rangedPointLight();   // range 6: the window fades it to 0
tessera::Light softSpot();           // theta_i 0.25 < theta_o 0.55, exponent 2
tessera::Light hardSpot();           // theta_i = theta_o = 0.45: a hard edge
tessera::Light distantLight();
tessera::Light ambientLight();

// A sphere, a mirrored sphere, a box and a floor with Phong materials
// (extras.phong style, every coefficient fixed), and a double-sided panel
// seen from behind; perspective camera unless `ortho`. No lights: the test
// adds them.
tessera::Scene room(bool ortho);

// Two quads with Phong materials and big triangles, for Gouraud's
// perspective-correct interpolation and the flat variant.
tessera::Scene coarse(bool ortho);

// Textured quads: bilinear base colour, metallic-roughness and emissive
// textures (magnified), a NEAREST-sampled quad, a minified trilinear one,
// and an alpha-masked quad in front of an opaque one.
tessera::Scene textured(bool ortho);

// Metallic-roughness materials (a dielectric, a metal, a rough one and the
// glTF default material), no lights, no ambient and no camera: the default
// rig and the default framing.
tessera::Scene defaults();

}  // namespace reference::scenes
