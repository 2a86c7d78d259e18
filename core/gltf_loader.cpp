// glTF 2.0 -> Scene, following shared SCENES.md.
//
// tinygltf parses the JSON and loads the buffers. Everything it leaves
// unchecked (accessor and bufferView bounds, index ranges, node cycles, the
// shapes of extras) is checked here, so bad input gives an Error naming the
// file and the JSON path, never a crash. tinygltf's Value::Get asserts on the
// wrong type, so every Get below is guarded by IsObject/IsArray/IsNumber/Has.
#include "core/gltf_loader.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace tessera {
namespace {

static_assert(std::endian::native == std::endian::little,
              "glTF buffers are little-endian and are read with memcpy");

using tinygltf::Value;

// An accessor without a bufferView is all zeros (plus sparse values); without
// this cap its `count` alone could ask for any amount of memory.
constexpr size_t kMaxElementsWithoutView = size_t{1} << 24;

std::string trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

// tinygltf's messages are newline-separated; ours are one line each.
std::vector<std::string> messageLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    line = trim(line);
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

std::string oneLine(const std::string& text) {
  std::string out;
  for (const std::string& line : messageLines(text)) {
    if (!out.empty()) out += "; ";
    out += line;
  }
  return out;
}

std::string indexed(const std::string& array, size_t index) {
  return array + "[" + std::to_string(index) + "]";
}

// Textures are a later feature: every image is accepted without decoding, so
// a textured model still loads. tinygltf itself still reports image files
// that are missing, before it calls this.
bool acceptImageWithoutDecoding(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                                const unsigned char*, int, void*) {
  return true;
}

// The metallic-roughness mapping of SCENES.md "Materials".
Material fromMetallicRoughness(Vec3 base, double metallic, double roughness, Vec3 emission) {
  // The factors are defined on [0, 1]; outside it the mapping gives negative
  // coefficients.
  const float m = static_cast<float>(std::clamp(metallic, 0.0, 1.0));
  const double rho = std::clamp(roughness, 0.0, 1.0);
  const double rho4 = rho * rho * rho * rho;
  Material out;
  out.diffuse = base * (1.0f - m);
  out.specular = glm::mix(Vec3(0.04f), base, m);
  out.ambient = out.diffuse;
  out.emission = emission;
  // rho = 0 would divide by zero; the clamp's upper end is the limit.
  out.shininess =
      rho4 > 0.0 ? static_cast<float>(std::clamp(2.0 / rho4 - 2.0, 1.0, 2048.0)) : 2048.0f;
  return out;
}

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

bool finiteFloat(double x) { return std::isfinite(static_cast<float>(x)); }

// Which accessor shapes and component types a use accepts (glTF 2.0 3.7.2).
enum class AccessorUse { Vec3Float, TexCoord, Index };

int componentCount(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float: return 3;
    case AccessorUse::TexCoord: return 2;
    case AccessorUse::Index: return 1;
  }
  return 1;
}

int expectedType(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float: return TINYGLTF_TYPE_VEC3;
    case AccessorUse::TexCoord: return TINYGLTF_TYPE_VEC2;
    case AccessorUse::Index: return TINYGLTF_TYPE_SCALAR;
  }
  return TINYGLTF_TYPE_SCALAR;
}

const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown";
  }
}

bool componentTypeAllowed(AccessorUse use, int component_type, bool normalized) {
  switch (use) {
    case AccessorUse::Vec3Float: return component_type == TINYGLTF_COMPONENT_TYPE_FLOAT;
    case AccessorUse::TexCoord:
      return component_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
             (normalized && (component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                             component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    case AccessorUse::Index:
      return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
             component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
             component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }
  return false;
}

const char* allowedComponentTypes(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float: return "FLOAT (5126)";
    case AccessorUse::TexCoord: return "FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
    case AccessorUse::Index: return "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT";
  }
  return "";
}

// Only the component types componentTypeAllowed admits reach here.
size_t componentSize(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    default: return 4;  // FLOAT, UNSIGNED_INT
  }
}

double decodeComponent(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, sizeof v);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
  }
}

std::string lightTypeName(const std::string& type) { return "\"" + type + "\""; }

// Turns one parsed tinygltf::Model into a Scene. One instance per load; it
// holds the state of that load only.
class SceneBuilder {
 public:
  SceneBuilder(std::string file, const tinygltf::Model& model, std::vector<std::string>& warnings)
      : file_(std::move(file)), model_(model), warnings_(warnings) {}

  Status build(const LoadOptions& options, const std::string& fallback_name, Scene& scene);

 private:
  Error fail(const std::string& problem) const {
    return makeError(ErrorKind::Scene, file_ + ": " + problem);
  }
  void warn(const std::string& problem) { warnings_.push_back(file_ + ": " + problem); }

  Status checkExtensions();
  Status convertMaterials();
  Status convertMaterial(size_t index, Material& out);
  uint32_t defaultMaterial();
  Status checkHierarchy();
  Status localMatrix(size_t node_index, glm::dmat4& out) const;
  Status visitNode(size_t node_index, const glm::dmat4& world);
  Status instancesOf(size_t mesh_index, const glm::dmat4& world);
  Status buildMesh(size_t mesh_index, size_t primitive_index, Mesh& out);
  Status addLight(size_t node_index, const glm::dmat4& world);
  Status setCamera(size_t node_index, const glm::dmat4& world);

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
  std::vector<std::string>& warnings_;
  Scene scene_;
  // Per glTF mesh and primitive: -2 not built yet, -1 skipped, else the index
  // in scene_.meshes, so a primitive used by several nodes is stored once.
  std::vector<std::vector<int>> mesh_cache_;
  std::vector<bool> mode_warned_;
  std::optional<uint32_t> default_material_;
  int camera_node_ = -1;
  glm::dmat4 camera_world_{1.0};
};

Status SceneBuilder::viewBytes(int view_index, size_t offset, size_t count, size_t element_size,
                               bool use_view_stride, const std::string& who,
                               const unsigned char*& data, size_t& stride) const {
  if (view_index < 0 || static_cast<size_t>(view_index) >= model_.bufferViews.size())
    return fail(who + " refers to bufferView " + std::to_string(view_index) +
                ", which does not exist");
  const std::string view_path = indexed("bufferViews", static_cast<size_t>(view_index));
  const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(view_index)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model_.buffers.size())
    return fail(view_path + " refers to buffer " + std::to_string(view.buffer) +
                ", which does not exist");
  const tinygltf::Buffer& buffer = model_.buffers[static_cast<size_t>(view.buffer)];
  const size_t buffer_size = buffer.data.size();
  if (view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset)
    return fail(view_path + " (byteOffset " + std::to_string(view.byteOffset) + ", byteLength " +
                std::to_string(view.byteLength) + ") runs past the end of " +
                indexed("buffers", static_cast<size_t>(view.buffer)) + " (" +
                std::to_string(buffer_size) + " bytes)");

  stride = (use_view_stride && view.byteStride != 0) ? view.byteStride : element_size;
  if (stride < element_size)
    return fail(view_path + ".byteStride " + std::to_string(stride) +
                " is smaller than the elements of " + who + " (" + std::to_string(element_size) +
                " bytes)");
  // offset + stride * (count - 1) + element_size <= byteLength, without overflow.
  if (count > 0) {
    const bool fits = offset <= view.byteLength && element_size <= view.byteLength - offset &&
                      (count - 1) <= (view.byteLength - offset - element_size) / stride;
    if (!fits)
      return fail(who + " (" + std::to_string(count) + " elements of " +
                  std::to_string(element_size) + " bytes, byteOffset " + std::to_string(offset) +
                  ", stride " + std::to_string(stride) + ") runs past the end of " + view_path +
                  " (" + std::to_string(view.byteLength) + " bytes)");
  }
  data = buffer.data.data() + view.byteOffset + offset;
  return {};
}

// Reads accessor `index` (used by `user`, a JSON path) into `out`: `count`
// elements of componentCount(use) values each, every byte bounds-checked.
template <class T>
Status SceneBuilder::readAccessor(int index, const std::string& user, AccessorUse use,
                                  std::vector<T>& out, size_t& count) const {
  if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
    return fail(user + " refers to accessor " + std::to_string(index) + ", which does not exist");
  const std::string path = indexed("accessors", static_cast<size_t>(index));
  const std::string who = user + " (" + path + ")";
  const tinygltf::Accessor& accessor = model_.accessors[static_cast<size_t>(index)];
  if (accessor.type != expectedType(use))
    return fail(who + " has type " + typeName(accessor.type) + ", expected " +
                typeName(expectedType(use)));
  if (!componentTypeAllowed(use, accessor.componentType, accessor.normalized))
    return fail(who + " has componentType " + std::to_string(accessor.componentType) +
                (accessor.normalized ? " (normalized)" : "") + ", expected " +
                allowedComponentTypes(use));

  const size_t components = static_cast<size_t>(componentCount(use));
  const size_t component_size = componentSize(accessor.componentType);
  const size_t element_size = components * component_size;
  count = accessor.count;
  if (accessor.bufferView < 0 && count > kMaxElementsWithoutView)
    return fail(who + " has " + std::to_string(count) + " elements and no bufferView; at most " +
                std::to_string(kMaxElementsWithoutView) + " are accepted");

  const unsigned char* data = nullptr;
  size_t stride = 0;
  if (accessor.bufferView >= 0) {
    // Bounds first: they also cap `count` by the buffer's size before allocating.
    if (Status s = viewBytes(accessor.bufferView, accessor.byteOffset, count, element_size,
                             /*use_view_stride=*/true, who, data, stride);
        !s.ok())
      return s;
  }
  out.assign(count * components, T{});
  if (data != nullptr) {
    for (size_t i = 0; i < count; ++i)
      for (size_t c = 0; c < components; ++c)
        out[i * components + c] = static_cast<T>(decodeComponent(
            data + i * stride + c * component_size, accessor.componentType, accessor.normalized));
  }

  if (!accessor.sparse.isSparse) return {};
  // Sparse: `count` (index, value) pairs, each tightly packed, replace
  // elements of the dense data (or of zeros).
  const auto& sparse = accessor.sparse;
  const std::string sparse_who = who + ".sparse";
  if (sparse.count < 1 || static_cast<size_t>(sparse.count) > count)
    return fail(sparse_who + ".count " + std::to_string(sparse.count) + " is not in [1, " +
                std::to_string(count) + "]");
  if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
    return fail(sparse_who + " has a negative byteOffset");
  const int index_type = sparse.indices.componentType;
  if (!componentTypeAllowed(AccessorUse::Index, index_type, false))
    return fail(sparse_who + ".indices has componentType " + std::to_string(index_type) +
                ", expected " + allowedComponentTypes(AccessorUse::Index));
  const size_t sparse_count = static_cast<size_t>(sparse.count);
  const unsigned char* index_data = nullptr;
  const unsigned char* value_data = nullptr;
  size_t index_stride = 0;
  size_t value_stride = 0;
  if (Status s =
          viewBytes(sparse.indices.bufferView, static_cast<size_t>(sparse.indices.byteOffset),
                    sparse_count, componentSize(index_type), /*use_view_stride=*/false,
                    sparse_who + ".indices", index_data, index_stride);
      !s.ok())
    return s;
  if (Status s = viewBytes(sparse.values.bufferView, static_cast<size_t>(sparse.values.byteOffset),
                           sparse_count, element_size, /*use_view_stride=*/false,
                           sparse_who + ".values", value_data, value_stride);
      !s.ok())
    return s;
  for (size_t k = 0; k < sparse_count; ++k) {
    const double target = decodeComponent(index_data + k * index_stride, index_type, false);
    if (target >= static_cast<double>(count))
      return fail(sparse_who + ".indices[" + std::to_string(k) +
                  "] = " + std::to_string(static_cast<uint64_t>(target)) + " is not below count " +
                  std::to_string(count));
    const size_t i = static_cast<size_t>(target);
    for (size_t c = 0; c < components; ++c)
      out[i * components + c] =
          static_cast<T>(decodeComponent(value_data + k * value_stride + c * component_size,
                                         accessor.componentType, accessor.normalized));
  }
  return {};
}

Status SceneBuilder::phongObject(const Value& extras, const std::string& path,
                                 const Value*& phong) const {
  phong = nullptr;
  // extras may be any JSON value; only an object can carry "phong".
  if (!extras.IsObject() || !extras.Has("phong")) return {};
  const Value& value = extras.Get("phong");
  if (!value.IsObject()) return fail(path + ".extras.phong must be a JSON object");
  phong = &value;
  return {};
}

Status SceneBuilder::readTriple(const Value& phong, const char* key, const std::string& path,
                                std::optional<Vec3>& out) const {
  out.reset();
  if (!phong.Has(key)) return {};
  const Value& value = phong.Get(key);
  const std::string field = path + ".extras.phong." + key;
  const Error bad = fail(field + " must be an array of 3 finite numbers");
  if (!value.IsArray() || value.ArrayLen() != 3) return bad;
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const Value& e = value.Get(k);
    if (!e.IsNumber() || !finiteFloat(e.GetNumberAsDouble())) return bad;
    v[k] = static_cast<float>(e.GetNumberAsDouble());
  }
  out = v;
  return {};
}

Status SceneBuilder::readNumber(const Value& phong, const char* key, const std::string& path,
                                std::optional<double>& out) const {
  out.reset();
  if (!phong.Has(key)) return {};
  const Value& value = phong.Get(key);
  if (!value.IsNumber() || !finiteFloat(value.GetNumberAsDouble()))
    return fail(path + ".extras.phong." + key + " must be a finite number");
  out = value.GetNumberAsDouble();
  return {};
}

Status SceneBuilder::checkExtensions() {
  for (const std::string& name : model_.extensionsRequired) {
    // Compressed geometry cannot be read at all without the extension.
    if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression")
      return fail("requires extension " + name + " (compressed geometry), which is not supported");
    if (name != "KHR_lights_punctual")
      warn("requires extension " + name + ", which is not supported; it is ignored");
  }
  if (!model_.textures.empty()) warn("textures are not supported yet; using material factors");
  return {};
}

Status SceneBuilder::convertMaterial(size_t index, Material& out) {
  const tinygltf::Material& source = model_.materials[index];
  const std::string path = indexed("materials", index);
  const tinygltf::PbrMetallicRoughness& pbr = source.pbrMetallicRoughness;

  Vec3 base(1.0f);
  if (pbr.baseColorFactor.size() >= 3)
    base =
        Vec3(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
             static_cast<float>(pbr.baseColorFactor[2]));
  Vec3 emission(0.0f);
  if (source.emissiveFactor.size() == 3)
    emission = Vec3(static_cast<float>(source.emissiveFactor[0]),
                    static_cast<float>(source.emissiveFactor[1]),
                    static_cast<float>(source.emissiveFactor[2]));
  if (!isFinite(base) || !isFinite(emission) || !finiteFloat(pbr.metallicFactor) ||
      !finiteFloat(pbr.roughnessFactor))
    return fail(path + " has a factor that is not a finite number");

  out = fromMetallicRoughness(base, pbr.metallicFactor, pbr.roughnessFactor, emission);
  out.name = source.name;

  const Value* phong = nullptr;
  if (Status s = phongObject(source.extras, path, phong); !s.ok()) return s;
  if (phong != nullptr) {
    // Each field present overrides its own coefficient only.
    std::optional<Vec3> triple;
    const std::pair<const char*, Vec3*> fields[] = {{"ambient", &out.ambient},
                                                    {"diffuse", &out.diffuse},
                                                    {"specular", &out.specular},
                                                    {"emission", &out.emission}};
    for (const auto& [key, target] : fields) {
      if (Status s = readTriple(*phong, key, path, triple); !s.ok()) return s;
      if (triple) *target = *triple;
    }
    std::optional<double> shininess;
    if (Status s = readNumber(*phong, "shininess", path, shininess); !s.ok()) return s;
    if (shininess) {
      if (*shininess < 0.0) return fail(path + ".extras.phong.shininess must be >= 0");
      out.shininess = static_cast<float>(*shininess);
    }
  }

  out.double_sided = source.doubleSided;
  if (source.alphaMode == "MASK") {
    out.alpha_mode = AlphaMode::Mask;
  } else if (source.alphaMode == "BLEND") {
    out.alpha_mode = AlphaMode::Blend;
  } else {
    if (source.alphaMode != "OPAQUE")
      warn(path + ".alphaMode \"" + source.alphaMode + "\" is unknown; using OPAQUE");
    out.alpha_mode = AlphaMode::Opaque;
  }
  if (!finiteFloat(source.alphaCutoff) || source.alphaCutoff < 0.0)
    return fail(path + ".alphaCutoff must be a finite number >= 0");
  out.alpha_cutoff = static_cast<float>(source.alphaCutoff);
  return {};
}

Status SceneBuilder::convertMaterials() {
  scene_.materials.resize(model_.materials.size());
  for (size_t i = 0; i < model_.materials.size(); ++i)
    if (Status s = convertMaterial(i, scene_.materials[i]); !s.ok()) return s;
  return {};
}

// glTF's default material (B = 1, m = 1, rho = 1), appended once when needed.
uint32_t SceneBuilder::defaultMaterial() {
  if (!default_material_) {
    Material m = fromMetallicRoughness(Vec3(1.0f), 1.0, 1.0, Vec3(0.0f));
    m.name = "default";
    default_material_ = static_cast<uint32_t>(scene_.materials.size());
    scene_.materials.push_back(std::move(m));
  }
  return *default_material_;
}

// glTF nodes must form disjoint trees. Checked once for all nodes, so the
// traversal below can neither loop nor revisit a subtree.
Status SceneBuilder::checkHierarchy() {
  const size_t n = model_.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i) {
    for (int child : model_.nodes[i].children) {
      if (child < 0 || static_cast<size_t>(child) >= n)
        return fail(indexed("nodes", i) + ".children refers to node " + std::to_string(child) +
                    ", which does not exist");
      const size_t c = static_cast<size_t>(child);
      if (parent[c] >= 0)
        return fail(indexed("nodes", c) + " has more than one parent (" +
                    indexed("nodes", static_cast<size_t>(parent[c])) + " and " +
                    indexed("nodes", i) + ")");
      parent[c] = static_cast<int>(i);
    }
  }
  // With one parent each, a cycle is a parent chain that comes back to itself.
  enum : char { kUnseen, kOnChain, kDone };
  std::vector<char> state(n, kUnseen);
  std::vector<size_t> chain;
  for (size_t i = 0; i < n; ++i) {
    chain.clear();
    int j = static_cast<int>(i);
    while (j >= 0 && state[static_cast<size_t>(j)] == kUnseen) {
      state[static_cast<size_t>(j)] = kOnChain;
      chain.push_back(static_cast<size_t>(j));
      j = parent[static_cast<size_t>(j)];
    }
    if (j >= 0 && state[static_cast<size_t>(j)] == kOnChain)
      return fail(indexed("nodes", static_cast<size_t>(j)) +
                  " is its own ancestor (a cycle in the node hierarchy)");
    for (size_t k : chain) state[k] = kDone;
  }
  return {};
}

Status SceneBuilder::localMatrix(size_t node_index, glm::dmat4& out) const {
  const tinygltf::Node& node = model_.nodes[node_index];
  const std::string path = indexed("nodes", node_index);
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) return fail(path + ".matrix must have 16 numbers");
    out = glm::make_mat4(node.matrix.data());  // both column-major
  } else {
    glm::dvec3 t(0.0), s(1.0);
    glm::dquat r(1.0, 0.0, 0.0, 0.0);  // glm's constructor order is (w, x, y, z)
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) return fail(path + ".translation must have 3 numbers");
      t = glm::make_vec3(node.translation.data());
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) return fail(path + ".rotation must have 4 numbers");
      // glTF stores x, y, z, w.
      r = glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      const double length = glm::length(r);
      if (!(length > 0.0) || !std::isfinite(length))
        return fail(path + ".rotation is not a rotation quaternion");
      r /= length;  // exporters round; an unnormalized quaternion would also scale
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) return fail(path + ".scale must have 3 numbers");
      s = glm::make_vec3(node.scale.data());
    }
    glm::dmat4 m = glm::mat4_cast(r);
    m[0] *= s.x;
    m[1] *= s.y;
    m[2] *= s.z;
    m[3] = glm::dvec4(t, 1.0);
    out = m;  // T * R * S
  }
  if (!finite(out)) return fail(path + " has a transform that is not finite");
  return {};
}

Status SceneBuilder::buildMesh(size_t mesh_index, size_t primitive_index, Mesh& out) {
  const tinygltf::Mesh& source = model_.meshes[mesh_index];
  const tinygltf::Primitive& primitive = source.primitives[primitive_index];
  const std::string path = indexed("meshes", mesh_index) + indexed(".primitives", primitive_index);
  out.name = source.name.empty() ? indexed("meshes", mesh_index) : source.name;
  if (source.primitives.size() > 1) out.name += "/" + std::to_string(primitive_index);

  auto attribute = [&](const char* name) {
    const auto it = primitive.attributes.find(name);
    return it == primitive.attributes.end() ? -1 : it->second;
  };

  // Reads one float attribute into Vecs, checking count and finiteness.
  auto readVectors = [&](const char* name, AccessorUse use, size_t expected_count, auto& result) {
    const std::string attr_path = path + ".attributes." + name;
    std::vector<float> values;
    size_t count = 0;
    if (Status s = readAccessor(attribute(name), attr_path, use, values, count); !s.ok()) return s;
    if (expected_count != SIZE_MAX && count != expected_count)
      return Status(fail(attr_path + " has " + std::to_string(count) +
                         " elements, but POSITION has " + std::to_string(expected_count)));
    const size_t components = static_cast<size_t>(componentCount(use));
    result.resize(count);
    for (size_t i = 0; i < count; ++i) {
      for (size_t c = 0; c < components; ++c) {
        const float v = values[i * components + c];
        if (!std::isfinite(v))
          return Status(fail(attr_path + " element " + std::to_string(i) + " is not finite"));
        result[i][static_cast<int>(c)] = v;
      }
    }
    return Status();
  };

  if (Status s = readVectors("POSITION", AccessorUse::Vec3Float, SIZE_MAX, out.positions); !s.ok())
    return s;
  const size_t vertex_count = out.positions.size();
  if (vertex_count > UINT32_MAX)
    return fail(path + ".attributes.POSITION has more vertices than 32-bit indices can address");
  const bool has_normals = attribute("NORMAL") >= 0;
  if (has_normals) {
    if (Status s = readVectors("NORMAL", AccessorUse::Vec3Float, vertex_count, out.normals);
        !s.ok())
      return s;
  }
  if (attribute("TEXCOORD_0") >= 0) {
    if (Status s = readVectors("TEXCOORD_0", AccessorUse::TexCoord, vertex_count, out.texcoords);
        !s.ok())
      return s;
  }

  if (primitive.indices >= 0) {
    const std::string indices_path = path + ".indices";
    size_t count = 0;
    if (Status s =
            readAccessor(primitive.indices, indices_path, AccessorUse::Index, out.indices, count);
        !s.ok())
      return s;
    for (size_t k = 0; k < out.indices.size(); ++k)
      if (out.indices[k] >= vertex_count)
        return fail(indices_path + " element " + std::to_string(k) + " is " +
                    std::to_string(out.indices[k]) + ", not below the vertex count " +
                    std::to_string(vertex_count));
  } else {
    out.indices.resize(vertex_count);
    for (size_t k = 0; k < vertex_count; ++k) out.indices[k] = static_cast<uint32_t>(k);
  }
  if (out.indices.size() % 3 != 0) {
    warn(path + " has " + std::to_string(out.indices.size()) +
         " indices, not a multiple of 3; the last " + std::to_string(out.indices.size() % 3) +
         " are dropped");
    out.indices.resize(out.indices.size() - out.indices.size() % 3);
  }

  if (primitive.material >= 0) {
    if (static_cast<size_t>(primitive.material) >= model_.materials.size())
      return fail(path + ".material refers to material " + std::to_string(primitive.material) +
                  ", which does not exist");
    out.material = static_cast<uint32_t>(primitive.material);
  } else {
    out.material = defaultMaterial();
  }

  if (!has_normals) computeVertexNormals(out);
  return {};
}

Status SceneBuilder::instancesOf(size_t mesh_index, const glm::dmat4& world) {
  const tinygltf::Mesh& source = model_.meshes[mesh_index];
  std::vector<int>& cache = mesh_cache_[mesh_index];
  if (cache.empty()) cache.assign(source.primitives.size(), -2);
  for (size_t p = 0; p < source.primitives.size(); ++p) {
    if (cache[p] == -2) {
      const tinygltf::Primitive& primitive = source.primitives[p];
      const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES) {
        if (!mode_warned_[mesh_index]) {
          warn(indexed("meshes", mesh_index) + " has primitives of mode " + std::to_string(mode) +
               " (not TRIANGLES); they are skipped");
          mode_warned_[mesh_index] = true;
        }
        cache[p] = -1;
      } else if (primitive.attributes.find("POSITION") == primitive.attributes.end()) {
        warn(indexed("meshes", mesh_index) + indexed(".primitives", p) +
             " has no POSITION attribute; it is skipped");
        cache[p] = -1;
      } else {
        Mesh mesh;
        if (Status s = buildMesh(mesh_index, p, mesh); !s.ok()) return s;
        cache[p] = static_cast<int>(scene_.meshes.size());
        scene_.meshes.push_back(std::move(mesh));
      }
    }
    if (cache[p] >= 0)
      scene_.instances.push_back(MeshInstance{static_cast<uint32_t>(cache[p]), Mat4(world)});
  }
  return {};
}

Status SceneBuilder::addLight(size_t node_index, const glm::dmat4& world) {
  const tinygltf::Node& node = model_.nodes[node_index];
  const auto ext = node.extensions.find("KHR_lights_punctual");
  if (ext == node.extensions.end()) return {};
  const std::string ext_path = indexed("nodes", node_index) + ".extensions.KHR_lights_punctual";
  const Value& value = ext->second;
  if (!value.IsObject() || !value.Has("light") || !value.Get("light").IsNumber())
    return fail(ext_path + ".light must be a light index");
  const double light_index = value.Get("light").GetNumberAsDouble();
  if (!(light_index >= 0.0) || light_index != std::floor(light_index) ||
      light_index >= static_cast<double>(model_.lights.size()))
    return fail(ext_path + ".light refers to light " + std::to_string(light_index) +
                ", which does not exist");
  const size_t l = static_cast<size_t>(light_index);
  const tinygltf::Light& source = model_.lights[l];
  const std::string path = indexed("extensions.KHR_lights_punctual.lights", l);

  Light light;
  light.name = source.name.empty() ? node.name : source.name;
  if (source.type == "point") {
    light.type = LightType::Point;
  } else if (source.type == "spot") {
    light.type = LightType::Spot;
  } else if (source.type == "directional") {
    light.type = LightType::Distant;
  } else {
    warn(path + " has unknown type " + lightTypeName(source.type) + "; it is skipped");
    return {};
  }

  Vec3 color(1.0f);  // tinygltf leaves `color` empty when the file omits it
  if (!source.color.empty()) {
    if (source.color.size() != 3 || !finiteFloat(source.color[0]) ||
        !finiteFloat(source.color[1]) || !finiteFloat(source.color[2]))
      return fail(path + ".color must be an array of 3 finite numbers");
    color = Vec3(static_cast<float>(source.color[0]), static_cast<float>(source.color[1]),
                 static_cast<float>(source.color[2]));
  }
  if (!finiteFloat(source.intensity) || source.intensity < 0.0)
    return fail(path + ".intensity must be a finite number >= 0");
  light.ambient = Vec3(0.0f);
  light.diffuse = light.specular = color * static_cast<float>(source.intensity);

  if (light.type != LightType::Distant) {
    light.attenuation = Vec3(0.0f, 0.0f, 1.0f);  // inverse square
    if (!finiteFloat(source.range) || source.range < 0.0)
      return fail(path + ".range must be a finite number > 0");
    light.range = source.range > 0.0 ? static_cast<float>(source.range) : kInfinity;
  }
  if (light.type == LightType::Spot) {
    const double inner = source.spot.innerConeAngle;
    const double outer = source.spot.outerConeAngle;
    const double half_pi = 0.5 * 3.14159265358979323846;
    if (!std::isfinite(inner) || !std::isfinite(outer) || inner < 0.0 || outer < 0.0 ||
        inner > half_pi || outer > half_pi)
      return fail(path + ".spot cone angles must be finite and in [0, pi/2]");
    light.inner_cone = static_cast<float>(inner);
    light.outer_cone = static_cast<float>(outer);
  }

  light.position = Vec3(world[3]);
  // The light points down its node's local -Z.
  const glm::dvec3 axis(world * glm::dvec4(0.0, 0.0, -1.0, 0.0));
  const double axis_length = glm::length(axis);
  if (axis_length > 0.0 && std::isfinite(axis_length)) {
    light.direction = Vec3(axis / axis_length);
  } else if (light.type != LightType::Point) {
    return fail(indexed("nodes", node_index) + " has a transform that collapses the light's " +
                "direction to zero");
  }
  if (!isFinite(light.position)) return fail(indexed("nodes", node_index) + " is not finite");

  const Value* phong = nullptr;
  if (Status s = phongObject(source.extras, path, phong); !s.ok()) return s;
  if (phong != nullptr) {
    std::optional<Vec3> triple;
    const std::pair<const char*, Vec3*> colours[] = {
        {"ambient", &light.ambient}, {"diffuse", &light.diffuse}, {"specular", &light.specular}};
    for (const auto& [key, target] : colours) {
      if (Status s = readTriple(*phong, key, path, triple); !s.ok()) return s;
      if (triple) *target = *triple;
    }
    if (Status s = readTriple(*phong, "attenuation", path, triple); !s.ok()) return s;
    if (triple) {
      const Vec3 abc = *triple;
      if (abc.x < 0.0f || abc.y < 0.0f || abc.z < 0.0f || maxComponent(abc) <= 0.0f)
        return fail(path + ".extras.phong.attenuation must be 3 numbers >= 0, not all zero");
      light.attenuation = abc;
    }
    std::optional<double> exponent;
    if (Status s = readNumber(*phong, "spotExponent", path, exponent); !s.ok()) return s;
    if (exponent) {
      if (*exponent < 0.0) return fail(path + ".extras.phong.spotExponent must be >= 0");
      light.spot_exponent = static_cast<float>(*exponent);
    }
  }
  scene_.lights.push_back(std::move(light));
  return {};
}

Status SceneBuilder::setCamera(size_t node_index, const glm::dmat4& world) {
  const tinygltf::Node& node = model_.nodes[node_index];
  const size_t c = static_cast<size_t>(node.camera);
  const tinygltf::Camera& source = model_.cameras[c];
  const std::string path = indexed("cameras", c);
  Camera camera;
  camera.name = source.name.empty() ? node.name : source.name;
  const double pi = 3.14159265358979323846;
  if (source.type == "perspective") {
    const tinygltf::PerspectiveCamera& p = source.perspective;
    camera.projection = ProjectionType::Perspective;
    if (!finiteFloat(p.yfov) || !(p.yfov > 0.0) || !(p.yfov < pi))
      return fail(path + ".perspective.yfov must be in (0, pi)");
    if (!finiteFloat(p.aspectRatio) || p.aspectRatio < 0.0)
      return fail(path + ".perspective.aspectRatio must be a finite number > 0");
    if (!finiteFloat(p.znear) || !(p.znear > 0.0))
      return fail(path + ".perspective.znear must be a finite number > 0");
    if (!finiteFloat(p.zfar) || p.zfar < 0.0 || (p.zfar > 0.0 && !(p.zfar > p.znear)))
      return fail(path + ".perspective.zfar must be a finite number > znear");
    camera.yfov = static_cast<float>(p.yfov);
    if (p.aspectRatio > 0.0) camera.aspect_ratio = static_cast<float>(p.aspectRatio);
    camera.znear = static_cast<float>(p.znear);
    // tinygltf stores an absent zfar as 0: the infinite projection.
    camera.zfar = p.zfar > 0.0 ? static_cast<float>(p.zfar) : kInfinity;
  } else if (source.type == "orthographic") {
    const tinygltf::OrthographicCamera& o = source.orthographic;
    camera.projection = ProjectionType::Orthographic;
    if (!finiteFloat(o.xmag) || !finiteFloat(o.ymag) || !(o.xmag > 0.0) || !(o.ymag > 0.0))
      return fail(path + ".orthographic.xmag and ymag must be finite numbers > 0");
    // An orthographic camera may have znear = 0; zfar is required.
    if (!finiteFloat(o.znear) || o.znear < 0.0)
      return fail(path + ".orthographic.znear must be a finite number >= 0");
    if (!finiteFloat(o.zfar) || !(o.zfar > o.znear))
      return fail(path + ".orthographic.zfar must be a finite number > znear");
    camera.xmag = static_cast<float>(o.xmag);
    camera.ymag = static_cast<float>(o.ymag);
    camera.znear = static_cast<float>(o.znear);
    camera.zfar = static_cast<float>(o.zfar);
  } else {
    return fail(path + ".type \"" + source.type + "\" is neither perspective nor orthographic");
  }
  camera.camera_to_world = Mat4(world);
  scene_.camera = std::move(camera);
  return {};
}

Status SceneBuilder::visitNode(size_t node_index, const glm::dmat4& world) {
  const tinygltf::Node& node = model_.nodes[node_index];
  const std::string path = indexed("nodes", node_index);
  if (node.mesh >= 0) {
    if (static_cast<size_t>(node.mesh) >= model_.meshes.size())
      return fail(path + ".mesh refers to mesh " + std::to_string(node.mesh) +
                  ", which does not exist");
    if (Status s = instancesOf(static_cast<size_t>(node.mesh), world); !s.ok()) return s;
  }
  if (node.camera >= 0) {
    if (static_cast<size_t>(node.camera) >= model_.cameras.size())
      return fail(path + ".camera refers to camera " + std::to_string(node.camera) +
                  ", which does not exist");
    // The lowest node index wins, whatever the traversal order.
    if (camera_node_ < 0 || static_cast<int>(node_index) < camera_node_) {
      camera_node_ = static_cast<int>(node_index);
      camera_world_ = world;
    }
  }
  return addLight(node_index, world);
}

Status SceneBuilder::build(const LoadOptions& options, const std::string& fallback_name,
                           Scene& scene) {
  if (Status s = checkExtensions(); !s.ok()) return s;
  if (Status s = convertMaterials(); !s.ok()) return s;
  if (Status s = checkHierarchy(); !s.ok()) return s;

  std::vector<int> roots;
  if (options.scene_index < -1)
    return fail("scene index " + std::to_string(options.scene_index) + " is not valid");
  const int scene_index = options.scene_index >= 0   ? options.scene_index
                          : model_.defaultScene >= 0 ? model_.defaultScene
                                                     : 0;
  const std::string scene_path = indexed("scenes", static_cast<size_t>(scene_index));
  if (model_.scenes.empty() && options.scene_index < 0 && model_.defaultScene < 0) {
    // glTF lets a file leave scenes out; its root nodes are then the scene.
    warn("has no scenes; drawing every root node");
    std::vector<bool> is_child(model_.nodes.size(), false);
    for (const tinygltf::Node& node : model_.nodes)
      for (int child : node.children) is_child[static_cast<size_t>(child)] = true;
    for (size_t i = 0; i < model_.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
    scene_.name = fallback_name;
  } else {
    if (static_cast<size_t>(scene_index) >= model_.scenes.size())
      return fail("scene " + std::to_string(scene_index) + " does not exist (the file has " +
                  std::to_string(model_.scenes.size()) + " scenes)");
    const tinygltf::Scene& source = model_.scenes[static_cast<size_t>(scene_index)];
    for (int root : source.nodes) {
      if (root < 0 || static_cast<size_t>(root) >= model_.nodes.size())
        return fail(scene_path + ".nodes refers to node " + std::to_string(root) +
                    ", which does not exist");
      roots.push_back(root);
    }
    scene_.name = source.name.empty() ? fallback_name : source.name;
    const Value* phong = nullptr;
    if (Status s = phongObject(source.extras, scene_path, phong); !s.ok()) return s;
    if (phong != nullptr) {
      std::optional<Vec3> ambient;
      if (Status s = readTriple(*phong, "ambient", scene_path, ambient); !s.ok()) return s;
      if (ambient) scene_.ambient = *ambient;
    }
  }

  mesh_cache_.assign(model_.meshes.size(), {});
  mode_warned_.assign(model_.meshes.size(), false);
  // Depth first, children in file order; iterative so deep chains cannot
  // exhaust the stack.
  std::vector<std::pair<int, glm::dmat4>> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.emplace_back(*it, glm::dmat4(1.0));
  while (!stack.empty()) {
    const auto [node_index, parent_world] = stack.back();
    stack.pop_back();
    const size_t n = static_cast<size_t>(node_index);
    glm::dmat4 local;
    if (Status s = localMatrix(n, local); !s.ok()) return s;
    const glm::dmat4 world = parent_world * local;
    if (!finite(world)) return fail(indexed("nodes", n) + " has a world transform that overflows");
    if (Status s = visitNode(n, world); !s.ok()) return s;
    const std::vector<int>& children = model_.nodes[n].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.emplace_back(*it, world);
  }
  if (camera_node_ >= 0) {
    if (Status s = setCamera(static_cast<size_t>(camera_node_), camera_world_); !s.ok()) return s;
  }
  scene = std::move(scene_);
  return {};
}

}  // namespace

Expected<LoadedScene> loadGltf(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Scene, file + ": " + problem);
  };
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return fail("no such file");
  if (!std::filesystem::is_regular_file(path, ec)) return fail("not a regular file");

  // The content decides, not the extension: a .glb starts with "glTF".
  char magic[4] = {};
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return fail("cannot open the file");
    in.read(magic, sizeof magic);
    if (in.gcount() < 4 && path.extension() == ".glb")
      return fail("truncated: too short for a binary glTF file");
  }
  const bool binary = std::memcmp(magic, "glTF", 4) == 0;
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  const bool looks_like_json = magic[0] == '{' || magic[0] == ' ' || magic[0] == '\n' ||
                               magic[0] == '\r' || magic[0] == '\t' ||
                               static_cast<unsigned char>(magic[0]) == 0xEF;  // UTF-8 BOM
  if (!binary && extension == ".glb" && !looks_like_json)
    return fail("not a binary glTF file (the first 4 bytes are not the magic \"glTF\")");

  try {
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(&acceptImageWithoutDecoding, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = binary ? gltf.LoadBinaryFromFile(&model, &err, &warn, file)
                           : gltf.LoadASCIIFromFile(&model, &err, &warn, file);
    if (!ok) {
      const std::string detail = oneLine(err.empty() ? warn : err);
      return fail(detail.empty() ? std::string("tinygltf could not parse the file") : detail);
    }
    // tinygltf only warns about image files it cannot find; SCENES.md refuses them.
    if (warn.find("Failed to load external 'uri' for image") != std::string::npos)
      return fail(oneLine(warn));

    LoadedScene loaded;
    // On success tinygltf's err may still hold non-fatal complaints.
    for (const std::string& line : messageLines(err)) loaded.warnings.push_back(file + ": " + line);
    for (const std::string& line : messageLines(warn))
      loaded.warnings.push_back(file + ": " + line);

    SceneBuilder builder(file, model, loaded.warnings);
    if (Status s = builder.build(options, path.stem().string(), loaded.scene); !s.ok())
      return s.error();
    return loaded;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorKind::Resource, file + ": out of memory while loading");
  } catch (const std::exception& e) {
    // tinygltf and its JSON parser may throw on malformed input.
    return fail(oneLine(e.what()));
  }
}

}  // namespace tessera
