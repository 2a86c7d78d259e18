// The glTF loader's inside (scene/gltf_*.cpp): the SceneBuilder that turns
// one parsed tinygltf::Model and the file's node and light records
// (gltf_records.h) into a Scene, and the helpers its parts share.
// One file per concern: gltf_loader.cpp (reading files, tinygltf, the
// entry points), gltf_fast_parse.cpp (nodes and lights read from the JSON
// text), gltf_records.cpp (the same from a tinygltf::Model),
// gltf_validate.cpp (indices, accessors, images, extensions),
// gltf_accessors.cpp (typed reads of buffer data), gltf_materials.cpp
// (materials and textures), gltf_nodes.cpp (hierarchy, meshes, instances),
// gltf_lights_cameras.cpp (KHR_lights_punctual and cameras), gltf_skins.cpp
// (the node hierarchy kept for animation, skins, morph targets, joints and
// weights), gltf_animation.cpp (animations).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>

#include <tessera/gltf.h>

#include "scene/gltf_records.h"
#include "scene/image_decode.h"
#include "scene/path_policy.h"

namespace tessera::gltf {

using tinygltf::Value;

inline std::string indexed(const std::string& array, size_t index) {
  return array + "[" + std::to_string(index) + "]";
}

// What one load may read and hold; tinygltf's FsCallbacks and image loader
// get it as user data. The first refusal is kept so that the error reported
// is ours (the policy's reason), not tinygltf's "File not found".
struct LoadContext {
  std::string file;  // the scene file, for messages
  const PathPolicy* policy = nullptr;
  std::string base;  // the folder given to tinygltf, absolute, ending in '/'
  uint64_t max_file_bytes = 0;
  uint64_t budget_left = 0;
  uint64_t max_image_pixels = 0;
  std::optional<Error> refusal;

  void refuse(ErrorKind kind, const std::string& problem) {
    if (!refusal) refusal = makeError(kind, file + ": " + problem);
  }
};

// tinygltf's image loader: checks an image's size from its header without
// decoding it (decoding waits until a material uses it).
bool checkImageWithoutDecoding(tinygltf::Image* image, const int index, std::string* err,
                               std::string* warn, int req_width, int req_height,
                               const unsigned char* bytes, int size, void* user);
// Width and height from a PNG or JPEG header; nullopt for anything else.
std::optional<std::pair<uint32_t, uint32_t>> imageDimensions(const unsigned char* p, size_t n);

// SCENES.md's metallic-roughness mapping into a Material.
Material fromMetallicRoughness(Vec3 base, double metallic, double roughness, Vec3 emission);

// Finite once stored as float (the Scene's type): a double past FLT_MAX
// would turn into Inf, and converting it is undefined behaviour besides.
inline bool finiteFloat(double x) {
  return std::isfinite(x) && std::abs(x) <= static_cast<double>(std::numeric_limits<float>::max());
}

inline bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!finiteFloat(m[c][r])) return false;
  return true;
}

// Which accessor shapes and component types a use accepts (glTF 2.0 3.7.2).
// Vec3Float: POSITION and NORMAL; Tangent: TANGENT (VEC4); Color: COLOR_0
// (VEC3 or VEC4, read as 4 components, alpha 1 for VEC3). Animation and
// skins (glTF 2.0 3.7.2.1, 3.8, 3.11): KeyTimes (SCALAR FLOAT sampler input),
// KeyRotation (VEC4 FLOAT or normalized 8/16-bit), KeyWeights (SCALAR FLOAT
// or normalized 8/16-bit), InverseBind (MAT4 FLOAT), Joints (VEC4
// UNSIGNED_BYTE or UNSIGNED_SHORT), JointWeights (VEC4 FLOAT or normalized
// UNSIGNED_BYTE or UNSIGNED_SHORT).
enum class AccessorUse {
  Vec3Float, TexCoord, Index, Tangent, Color,
  KeyTimes, KeyRotation, KeyWeights, InverseBind, Joints, JointWeights
};

// Components per element of a use (3 for Vec3Float, 2 for TexCoord, ...).
int componentCount(AccessorUse use);

// Turns one parsed tinygltf::Model into a Scene; its nodes and lights come
// from `records` (model.nodes and model.lights are not read). One instance
// per load; it holds the state of that load only.
class SceneBuilder {
 public:
  SceneBuilder(std::string file, const tinygltf::Model& model, const GltfRecords& records,
               std::vector<std::string>& warnings, uint64_t max_image_pixels,
               uint64_t& budget_left)
      : file_(std::move(file)),
        model_(model),
        records_(records),
        warnings_(warnings),
        max_image_pixels_(max_image_pixels),
        budget_left_(budget_left) {}

  Status build(const LoadOptions& options, const std::string& fallback_name, Scene& scene);

 private:
  Error fail(const std::string& problem) const {
    return makeError(ErrorKind::Scene, file_ + ": " + problem);
  }
  void warn(const std::string& problem) { warnings_.push_back(file_ + ": " + problem); }

  Status checkAsset() const;
  Status checkIndices() const;
  Status checkAccessors() const;
  Status checkImages() const;
  Status checkExtensions();
  Status convertMaterials();
  Status convertMaterial(size_t index, Material& out);
  uint32_t defaultMaterial();
  Status checkHierarchy();
  Status localMatrix(size_t node_index, glm::dmat4& out) const;
  Status visitNode(size_t node_index, const glm::dmat4& world);
  Status instancesOf(size_t mesh_index, const glm::dmat4& world);
  Status buildMesh(size_t mesh_index, size_t primitive_index, Mesh& out);
  // Animation (gltf_skins.cpp, gltf_animation.cpp; animation.h).
  Status readMorphAndSkin(size_t mesh_index, size_t primitive_index, Mesh& out);
  Status buildHierarchy(const std::vector<int>& roots);
  Status convertSkins();
  Status convertAnimations();
  Status checkAnimationExtensions() const;
  size_t morphTargetCount(size_t mesh_index) const;
  Status addLight(size_t node_index, const glm::dmat4& world);
  Status setCamera(size_t node_index, const glm::dmat4& world);
  Status makeCamera(size_t node_index, const glm::dmat4& world, Camera& camera) const;
  Status textureRef(const tinygltf::TextureInfo& info, const std::string& path, ColorSpace space,
                    TextureRef& out);
  Status textureRef(int index, int texcoord, const tinygltf::ExtensionMap& extensions,
                    const std::string& path, ColorSpace space, TextureRef& out);
  Status textureOf(size_t image_index, ColorSpace space, int32_t& out);
  Status decodedImage(size_t image_index, const DecodedImage*& out);
  void decodeTexturesAhead();
  bool imageBytes(size_t image_index, const unsigned char*& bytes, size_t& size) const;
  std::string imageWhat(size_t image_index) const;
  std::string textureName(size_t image_index) const;

  template <class T>
  Status readAccessor(int index, const std::string& user, AccessorUse use, std::vector<T>& out,
                      size_t& count) const;
  Status viewBytes(int view_index, size_t offset, size_t count, size_t element_size,
                   bool use_view_stride, const std::string& who, const unsigned char*& data,
                   size_t& stride) const;

  Status phongObject(const Value& extras, const std::string& path, const Value*& phong) const;
  Status readTriple(const Value& phong, const char* key, const std::string& path,
                    std::optional<Vec3>& out) const;
  Status readNumber(const Value& phong, const char* key, const std::string& path,
                    std::optional<double>& out) const;

  std::string file_;
  const tinygltf::Model& model_;
  const GltfRecords& records_;
  std::vector<std::string>& warnings_;
  uint64_t max_image_pixels_;
  uint64_t& budget_left_;
  bool quantized_ = false;  // KHR_mesh_quantization is used
  Scene scene_;
  // Decoded once per image; one Texture (mip chain) per image and colour space.
  std::vector<std::optional<DecodedImage>> images_;
  std::vector<std::array<int32_t, 2>> texture_of_image_;
  // Decoded, and made into mip chains (per colour space: [1] sRGB), in
  // parallel before the materials are converted (decodeTexturesAhead);
  // decodedImage and textureOf take them from here, in the order and with
  // the checks of a sequential load.
  std::vector<std::optional<Expected<DecodedImage>>> images_ahead_;
  std::vector<std::array<std::shared_ptr<const Texture>, 2>> textures_ahead_;
  std::vector<std::pair<int, glm::dmat4>> camera_nodes_;
  // Per glTF mesh and primitive: -2 not built yet, -1 skipped, else the index
  // in scene_.meshes, so a primitive used by several nodes is stored once.
  std::vector<std::vector<int>> mesh_cache_;
  std::vector<bool> mode_warned_;
  std::optional<uint32_t> default_material_;
  int camera_node_ = -1;
  // Per node, filled by visitNode: the instances and lights it placed.
  std::vector<std::vector<uint32_t>> node_instances_, node_lights_;
  glm::dmat4 camera_world_{1.0};
};

}  // namespace tessera::gltf
