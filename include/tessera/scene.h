// The scene: what a glTF file (or a caller building one in code) hands the
// renderer. Meshes stay in their own object space and are placed by
// instances, so a mesh used by many nodes is stored once.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <tessera/animation.h>
#include <tessera/camera.h>
#include <tessera/light.h>
#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/texture.h>

namespace tessera {

// One triangle list in object space (a glTF primitive of mode TRIANGLES).
struct Mesh {
  std::string name;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;    // one per position; computed when the file has none
  std::vector<Vec2> texcoords;  // TEXCOORD_0, one per position, or empty
  std::vector<Vec2> texcoords1; // TEXCOORD_1, one per position, or empty
  std::vector<Vec4> colors;     // COLOR_0 (linear RGBA; RGB files get A = 1), or empty
  // xyz unit tangent (object space), w = +-1 the bitangent's sign
  // (B = w cross(N, T)); from the file's TANGENT, else computed for a
  // material with a normal map (computeTangents), else empty.
  std::vector<Vec4> tangents;
  std::vector<uint32_t> indices;  // three per triangle, counter-clockwise front faces
  uint32_t material = 0;  // index into Scene::materials

  // Animation data (animation.h), drawn only through poseScene; the vertices
  // above are the unmorphed, unskinned bind pose.
  std::vector<MorphTarget> morph_targets;  // glTF primitive targets, in file order
  std::vector<float> morph_weights;        // the glTF mesh's default weights, or empty
  // JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1 (up to 8 influences): per
  // vertex, indices into the skin's joints and their weights (normalized at
  // load to sum to 1); each pair empty or one per position.
  std::vector<std::array<uint16_t, 4>> joints0, joints1;
  std::vector<Vec4> joint_weights0, joint_weights1;

  size_t triangleCount() const { return indices.size() / 3; }
};

// A mesh placed in the world by its node's composed matrix.
struct MeshInstance {
  uint32_t mesh = 0;
  Mat4 object_to_world{1.0f};
};

struct Scene {
  std::string name;
  std::vector<Mesh> meshes;
  std::vector<MeshInstance> instances;
  std::vector<Material> materials;
  std::vector<Light> lights;  // ambient lights included; they add to ambient
  Vec3 ambient{0.0f};  // La_scene, the global ambient light
  std::optional<Camera> camera;  // none: the renderer frames the scene (docs/scene-conventions.md)
  // Every camera node reachable from the scene, in node order (camera is the
  // first of them); selectCamera (core/gltf_loader.h) picks one by glTF
  // camera index or name.
  std::vector<Camera> cameras;
  std::vector<int> camera_indices;  // glTF cameras[] index of each of cameras
  // Decoded images with their mip chains, shared: copying a Scene copies pointers.
  std::vector<std::shared_ptr<const Texture>> textures;

  // Animation (animation.h): the hierarchy the data above was flattened
  // from (every node of the file, in file order), the roots of the scene
  // drawn, the file's animations and skins. Empty for a scene built in code
  // without them; poseScene draws them at a time.
  std::vector<Node> nodes;
  std::vector<uint32_t> root_nodes;
  std::vector<Animation> animations;
  std::vector<Skin> skins;

  size_t triangleCount() const {
    size_t n = 0;
    for (const MeshInstance& inst : instances) n += meshes[inst.mesh].triangleCount();
    return n;
  }
};

// Area-weighted vertex normals (docs/scene-conventions.md: "Missing normals are computed").
void computeVertexNormals(Mesh& mesh);

// Per-vertex tangents from positions, normals and the texcoord set `set`
// (0 or 1) (Lengyel's method: per-triangle dP/du accumulated by area, then
// made orthogonal to the normal); a vertex whose UVs are degenerate gets any
// unit vector perpendicular to its normal.
void computeTangents(Mesh& mesh, int set);

}  // namespace tessera
