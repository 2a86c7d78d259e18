// glTF 2.0 -> Scene, following shared SCENES.md.
//
// tinygltf parses the JSON and loads the buffers. Everything it leaves
// unchecked (accessor and bufferView bounds, index ranges, node cycles, the
// shapes of extras) is checked here, so bad input gives an Error naming the
// file and the JSON path, never a crash. tinygltf's Value::Get asserts on the
// wrong type, so every Get below is guarded by IsObject/IsArray/IsNumber/Has.
//
// tinygltf never touches the file system itself: the scene file is read
// here, and its FsCallbacks are ours (PathPolicy, size limits, and no
// wordexp path expansion -- CVE-2022-3008).
#include <tessera/gltf.h>

#include "scene/image_decode.h"
#include "scene/path_policy.h"
#include "core/memory_budget.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <tuple>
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

// tinygltf looks a URI up as JoinPath(base, uri) and then as "./" + uri (the
// working directory). The first becomes the policy's canonical path; the
// second, and anything refused, becomes "" so FileExists says no.
std::string expandFilePath(const std::string& joined, void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  if (joined.size() <= ctx.base.size() || joined.compare(0, ctx.base.size(), ctx.base) != 0)
    return "";
  const std::string uri = joined.substr(ctx.base.size());
  Expected<std::filesystem::path> resolved = ctx.policy->resolve(uri);
  if (!resolved) {
    ctx.refuse(ErrorKind::Scene, resolved.error().message);
    return "";
  }
  return resolved->string();
}

bool fileExists(const std::string& path, void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  if (path.empty()) return false;
  std::error_code ec;
  return ctx.policy->allows(std::filesystem::path(path)) &&
         std::filesystem::is_regular_file(path, ec);
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  // Checked again: the path comes from expandFilePath, but a link may have
  // been swapped in between.
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::canonical(path, ec);
  if (ec || !ctx.policy->allows(canonical)) {
    ctx.refuse(ErrorKind::Scene, path + " is outside the scene's folder");
    if (err) *err = "refused";
    return false;
  }
  Expected<std::vector<unsigned char>> bytes =
      readFileLimited(canonical, std::min(ctx.max_file_bytes, ctx.budget_left));
  if (!bytes) {
    ctx.refuse(bytes.error().kind, bytes.error().message + " (read for " + ctx.file + ")");
    if (err) *err = bytes.error().message;
    return false;
  }
  ctx.budget_left -= bytes->size();
  *out = std::move(*bytes);
  return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err = "tessera never writes through the scene loader";
  return false;
}

uint32_t bigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

// Width and height from a PNG (IHDR) or baseline/progressive JPEG (SOFn)
// header, without decoding; nullopt for anything else.
std::optional<std::pair<uint32_t, uint32_t>> imageDimensions(const unsigned char* p, size_t n) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n >= 24 && std::memcmp(p, kPng, 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0)
    return std::make_pair(bigEndian32(p + 16), bigEndian32(p + 20));
  if (n >= 4 && p[0] == 0xFF && p[1] == 0xD8) {
    size_t i = 2;
    while (i + 9 <= n) {
      if (p[i] != 0xFF) return std::nullopt;
      const unsigned char marker = p[i + 1];
      if (marker == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      const size_t length = (size_t{p[i + 2]} << 8) | p[i + 3];
      const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                       marker != 0xCC;
      if (sof) {
        const uint32_t h = (uint32_t{p[i + 5]} << 8) | p[i + 6];
        const uint32_t w = (uint32_t{p[i + 7]} << 8) | p[i + 8];
        return std::make_pair(w, h);
      }
      if (length < 2) return std::nullopt;
      i += 2 + length;
    }
  }
  return std::nullopt;
}

// tinygltf's image callback. Nothing is decoded here: an image whose header
// asks for more than the pixel limit is refused at once, and the encoded
// bytes of a URI image are kept (in Image::image) so that SceneBuilder
// decodes only the images that textures use, once each, through
// core/image_decode.h. Images inside a bufferView are checked after
// validation (SceneBuilder::checkImages): tinygltf hands their bytes over
// without checking the view's range.
bool checkImageWithoutDecoding(tinygltf::Image* image, const int index, std::string* err,
                               std::string*, int, int, const unsigned char* bytes, int size,
                               void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  if (image->bufferView >= 0 || bytes == nullptr || size <= 0) return true;
  const auto dims = imageDimensions(bytes, static_cast<size_t>(size));
  if (dims && uint64_t{dims->first} * dims->second > ctx.max_image_pixels) {
    ctx.refuse(ErrorKind::Resource,
               "images[" + std::to_string(index) + "] is " + std::to_string(dims->first) + "x" +
                   std::to_string(dims->second) + " pixels, over the limit of " +
                   std::to_string(ctx.max_image_pixels));
    if (err) *err += "image too large\n";
    return false;
  }
  image->image.assign(bytes, bytes + size);
  image->width = image->height = -1;  // encoded, not decoded
  image->as_is = true;
  return true;
}

// The metallic-roughness mapping of SCENES.md "Materials".
// (core/material.h's mapMetallicRoughness, which the resolve stage also uses
// per pixel for textured materials, so both agree bit for bit.)
Material fromMetallicRoughness(Vec3 base, double metallic, double roughness, Vec3 emission) {
  const PhongCoefficients c = mapMetallicRoughness(base, static_cast<float>(metallic),
                                                   static_cast<float>(roughness));
  Material out;
  out.diffuse = c.kd;
  out.specular = c.ks;
  out.ambient = c.ka;
  out.emission = emission;
  out.shininess = c.shininess;
  out.metallic = static_cast<float>(metallic);
  out.roughness = static_cast<float>(roughness);
  return out;
}

// Finite once stored as float (the Scene's type): a double past FLT_MAX
// would turn into Inf, and converting it is undefined behaviour besides.
bool finiteFloat(double x) {
  return std::isfinite(x) && std::abs(x) <= static_cast<double>(std::numeric_limits<float>::max());
}

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!finiteFloat(m[c][r])) return false;
  return true;
}

// Which accessor shapes and component types a use accepts (glTF 2.0 3.7.2).
// Vec3Float: POSITION and NORMAL; Tangent: TANGENT (VEC4); Color: COLOR_0
// (VEC3 or VEC4, read as 4 components, alpha 1 for VEC3).
enum class AccessorUse { Vec3Float, TexCoord, Index, Tangent, Color };

int componentCount(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float: return 3;
    case AccessorUse::TexCoord: return 2;
    case AccessorUse::Index: return 1;
    case AccessorUse::Tangent: return 4;
    case AccessorUse::Color: return 4;
  }
  return 1;
}

int expectedType(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float: return TINYGLTF_TYPE_VEC3;
    case AccessorUse::TexCoord: return TINYGLTF_TYPE_VEC2;
    case AccessorUse::Index: return TINYGLTF_TYPE_SCALAR;
    case AccessorUse::Tangent: return TINYGLTF_TYPE_VEC4;
    case AccessorUse::Color: return TINYGLTF_TYPE_VEC4;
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

// glTF 2.0 3.7.2.1, plus KHR_mesh_quantization (`quantized`), which lets
// positions, normals, tangents and texcoords be (normalized) 8- and 16-bit
// integers of either sign.
bool componentTypeAllowed(AccessorUse use, int component_type, bool normalized,
                          bool quantized = false) {
  const bool is_float = component_type == TINYGLTF_COMPONENT_TYPE_FLOAT;
  const bool small_int = component_type == TINYGLTF_COMPONENT_TYPE_BYTE ||
                         component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                         component_type == TINYGLTF_COMPONENT_TYPE_SHORT ||
                         component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  const bool unsigned_small = component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                              component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  const bool signed_small = component_type == TINYGLTF_COMPONENT_TYPE_BYTE ||
                            component_type == TINYGLTF_COMPONENT_TYPE_SHORT;
  switch (use) {
    case AccessorUse::Vec3Float: return is_float || (quantized && small_int);
    case AccessorUse::Tangent: return is_float || (quantized && signed_small && normalized);
    case AccessorUse::TexCoord:
      return is_float || (normalized && unsigned_small) || (quantized && small_int);
    case AccessorUse::Color: return is_float || (normalized && unsigned_small);
    case AccessorUse::Index:
      return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
             component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
             component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }
  return false;
}

const char* allowedComponentTypes(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float:
      return "FLOAT (5126), or 8/16-bit integers with KHR_mesh_quantization";
    case AccessorUse::Tangent:
      return "FLOAT, or normalized BYTE or SHORT with KHR_mesh_quantization";
    case AccessorUse::TexCoord:
      return "FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT (any 8/16-bit integer with "
             "KHR_mesh_quantization)";
    case AccessorUse::Color: return "FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
    case AccessorUse::Index: return "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT";
  }
  return "";
}

// Only the component types componentTypeAllowed admits reach here.
size_t componentSize(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    default: return 4;  // FLOAT, UNSIGNED_INT
  }
}

// Normalized integers as glTF 2.0 3.11 maps them: unsigned c / (2^n - 1),
// signed max(c / (2^(n-1) - 1), -1).
double decodeComponent(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t v = static_cast<int8_t>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, sizeof v);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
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
  SceneBuilder(std::string file, const tinygltf::Model& model, std::vector<std::string>& warnings,
               uint64_t max_image_pixels, uint64_t& budget_left)
      : file_(std::move(file)),
        model_(model),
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
  Status addLight(size_t node_index, const glm::dmat4& world);
  Status setCamera(size_t node_index, const glm::dmat4& world);
  Status makeCamera(size_t node_index, const glm::dmat4& world, Camera& camera) const;
  Status textureRef(const tinygltf::TextureInfo& info, const std::string& path, ColorSpace space,
                    TextureRef& out);
  Status textureRef(int index, int texcoord, const tinygltf::ExtensionMap& extensions,
                    const std::string& path, ColorSpace space, TextureRef& out);
  Status textureOf(size_t texture_index, ColorSpace space, int32_t& out);
  Status decodedImage(size_t image_index, const DecodedImage*& out);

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
  uint64_t max_image_pixels_;
  uint64_t& budget_left_;
  bool quantized_ = false;  // KHR_mesh_quantization is used
  Scene scene_;
  // Decoded once per image; one Texture (mip chain) per image and colour space.
  std::vector<std::optional<DecodedImage>> images_;
  std::vector<std::array<int32_t, 2>> texture_of_image_;
  std::vector<std::pair<int, glm::dmat4>> camera_nodes_;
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
  // COLOR_0 may be VEC3: read as RGBA with A = 1.
  const bool color3 = use == AccessorUse::Color && accessor.type == TINYGLTF_TYPE_VEC3;
  if (accessor.type != expectedType(use) && !color3)
    return fail(who + " has type " + typeName(accessor.type) + ", expected " +
                typeName(expectedType(use)) + (use == AccessorUse::Color ? " or VEC3" : ""));
  if (!componentTypeAllowed(use, accessor.componentType, accessor.normalized, quantized_))
    return fail(who + " has componentType " + std::to_string(accessor.componentType) +
                (accessor.normalized ? " (normalized)" : "") + ", expected " +
                allowedComponentTypes(use));

  const size_t out_components = static_cast<size_t>(componentCount(use));
  const size_t components = color3 ? 3 : out_components;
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
  out.assign(count * out_components, T{});
  if (color3)
    for (size_t i = 0; i < count; ++i) out[i * 4 + 3] = T(1);
  if (data != nullptr) {
    for (size_t i = 0; i < count; ++i)
      for (size_t c = 0; c < components; ++c)
        out[i * out_components + c] = static_cast<T>(decodeComponent(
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
      out[i * out_components + c] =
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

// glTF 2.0 only: asset.version "2.x" and a minVersion, if any, of 2.0.
Status SceneBuilder::checkAsset() const {
  const std::string& version = model_.asset.version;
  auto isMinor = [](const std::string& text, size_t from) {
    return from < text.size() && std::all_of(text.begin() + static_cast<std::ptrdiff_t>(from),
                                              text.end(), [](unsigned char c) {
                                                return std::isdigit(c) != 0;
                                              });
  };
  if (version.size() < 3 || version[0] != '2' || version[1] != '.' || !isMinor(version, 2))
    return fail("asset.version is \"" + version + "\"; only glTF 2.x is supported");
  const std::string& min_version = model_.asset.minVersion;
  if (!min_version.empty() && min_version != "2.0")
    return fail("asset.minVersion is \"" + min_version + "\"; only glTF 2.0 is supported");
  return {};
}

// Every index in the file names an element that exists, whether or not the
// scene drawn uses it: node, mesh, accessor, bufferView, buffer, material,
// texture, image, sampler, camera, light, skin.
Status SceneBuilder::checkIndices() const {
  // -1 is tinygltf's "absent"; `required` refuses it too.
  auto ref = [&](int index, size_t size, const std::string& path, const char* what,
                 bool required = false) -> Status {
    if ((index == -1 && !required) || (index >= 0 && static_cast<size_t>(index) < size)) return {};
    return fail(path + " refers to " + what + " " + std::to_string(index) +
                ", which does not exist (the file has " + std::to_string(size) + ")");
  };
  const size_t accessors = model_.accessors.size();
  for (size_t i = 0; i < accessors; ++i) {
    const tinygltf::Accessor& a = model_.accessors[i];
    const std::string path = indexed("accessors", i);
    if (Status s = ref(a.bufferView, model_.bufferViews.size(), path + ".bufferView", "bufferView");
        !s)
      return s;
    if (a.sparse.isSparse) {
      if (Status s = ref(a.sparse.indices.bufferView, model_.bufferViews.size(),
                         path + ".sparse.indices.bufferView", "bufferView", true);
          !s)
        return s;
      if (Status s = ref(a.sparse.values.bufferView, model_.bufferViews.size(),
                         path + ".sparse.values.bufferView", "bufferView", true);
          !s)
        return s;
    }
  }
  for (size_t i = 0; i < model_.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = model_.bufferViews[i];
    const std::string path = indexed("bufferViews", i);
    if (Status s = ref(v.buffer, model_.buffers.size(), path + ".buffer", "buffer", true); !s)
      return s;
    const size_t size = model_.buffers[static_cast<size_t>(v.buffer)].data.size();
    if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
      return fail(path + " (byteOffset " + std::to_string(v.byteOffset) + ", byteLength " +
                  std::to_string(v.byteLength) + ") runs past the end of " +
                  indexed("buffers", static_cast<size_t>(v.buffer)) + " (" +
                  std::to_string(size) + " bytes)");
    // glTF 2.0 5.11: byteStride is 4..252, a multiple of 4, when present.
    if (v.byteStride != 0 && (v.byteStride < 4 || v.byteStride > 252 || v.byteStride % 4 != 0))
      return fail(path + ".byteStride " + std::to_string(v.byteStride) +
                  " is not a multiple of 4 in [4, 252]");
  }
  for (size_t m = 0; m < model_.meshes.size(); ++m) {
    const tinygltf::Mesh& mesh = model_.meshes[m];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string path = indexed("meshes", m) + indexed(".primitives", p);
      for (const auto& [name, index] : prim.attributes)
        if (Status s = ref(index, accessors, path + ".attributes." + name, "accessor", true); !s)
          return s;
      if (Status s = ref(prim.indices, accessors, path + ".indices", "accessor"); !s) return s;
      if (Status s = ref(prim.material, model_.materials.size(), path + ".material", "material");
          !s)
        return s;
      for (size_t t = 0; t < prim.targets.size(); ++t)
        for (const auto& [name, index] : prim.targets[t])
          if (Status s = ref(index, accessors, path + indexed(".targets", t) + "." + name,
                             "accessor", true);
              !s)
            return s;
    }
  }
  for (size_t i = 0; i < model_.materials.size(); ++i) {
    const tinygltf::Material& mat = model_.materials[i];
    const std::string path = indexed("materials", i);
    const size_t textures = model_.textures.size();
    const std::pair<int, const char*> refs[] = {
        {mat.pbrMetallicRoughness.baseColorTexture.index,
         ".pbrMetallicRoughness.baseColorTexture.index"},
        {mat.pbrMetallicRoughness.metallicRoughnessTexture.index,
         ".pbrMetallicRoughness.metallicRoughnessTexture.index"},
        {mat.normalTexture.index, ".normalTexture.index"},
        {mat.occlusionTexture.index, ".occlusionTexture.index"},
        {mat.emissiveTexture.index, ".emissiveTexture.index"}};
    for (const auto& [index, field] : refs)
      if (Status s = ref(index, textures, path + field, "texture"); !s) return s;
  }
  for (size_t i = 0; i < model_.textures.size(); ++i) {
    const tinygltf::Texture& t = model_.textures[i];
    const std::string path = indexed("textures", i);
    if (Status s = ref(t.source, model_.images.size(), path + ".source", "image"); !s) return s;
    if (Status s = ref(t.sampler, model_.samplers.size(), path + ".sampler", "sampler"); !s)
      return s;
  }
  for (size_t i = 0; i < model_.images.size(); ++i)
    if (Status s = ref(model_.images[i].bufferView, model_.bufferViews.size(),
                       indexed("images", i) + ".bufferView", "bufferView");
        !s)
      return s;
  const size_t nodes = model_.nodes.size();
  for (size_t i = 0; i < nodes; ++i) {
    const tinygltf::Node& node = model_.nodes[i];
    const std::string path = indexed("nodes", i);
    if (Status s = ref(node.mesh, model_.meshes.size(), path + ".mesh", "mesh"); !s) return s;
    if (Status s = ref(node.camera, model_.cameras.size(), path + ".camera", "camera"); !s)
      return s;
    if (Status s = ref(node.skin, model_.skins.size(), path + ".skin", "skin"); !s) return s;
    for (size_t c = 0; c < node.children.size(); ++c)
      if (Status s = ref(node.children[c], nodes, path + indexed(".children", c), "node", true); !s)
        return s;
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext != node.extensions.end()) {
      const Value& value = ext->second;
      const std::string ext_path = path + ".extensions.KHR_lights_punctual.light";
      if (!value.IsObject() || !value.Has("light") || !value.Get("light").IsNumber())
        return fail(ext_path + " must be a light index");
      const double light = value.Get("light").GetNumberAsDouble();
      if (!(light >= 0.0) || light != std::floor(light) ||
          light >= static_cast<double>(model_.lights.size()))
        return fail(ext_path + " refers to light " + std::to_string(light) +
                    ", which does not exist (the file has " +
                    std::to_string(model_.lights.size()) + ")");
    }
  }
  for (size_t i = 0; i < model_.scenes.size(); ++i)
    for (size_t k = 0; k < model_.scenes[i].nodes.size(); ++k)
      if (Status s = ref(model_.scenes[i].nodes[k], nodes,
                         indexed("scenes", i) + indexed(".nodes", k), "node", true);
          !s)
        return s;
  if (model_.defaultScene >= 0 && static_cast<size_t>(model_.defaultScene) >= model_.scenes.size())
    return fail("scene refers to scene " + std::to_string(model_.defaultScene) +
                ", which does not exist (the file has " + std::to_string(model_.scenes.size()) +
                ")");
  for (size_t i = 0; i < model_.skins.size(); ++i) {
    const tinygltf::Skin& skin = model_.skins[i];
    const std::string path = indexed("skins", i);
    if (Status s = ref(skin.inverseBindMatrices, accessors, path + ".inverseBindMatrices",
                       "accessor");
        !s)
      return s;
    if (Status s = ref(skin.skeleton, nodes, path + ".skeleton", "node"); !s) return s;
    for (size_t j = 0; j < skin.joints.size(); ++j)
      if (Status s = ref(skin.joints[j], nodes, path + indexed(".joints", j), "node", true); !s)
        return s;
  }
  for (size_t i = 0; i < model_.animations.size(); ++i) {
    const tinygltf::Animation& anim = model_.animations[i];
    const std::string path = indexed("animations", i);
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const std::string cpath = path + indexed(".channels", c);
      if (Status s = ref(anim.channels[c].sampler, anim.samplers.size(), cpath + ".sampler",
                         "sampler", true);
          !s)
        return s;
      if (Status s = ref(anim.channels[c].target_node, nodes, cpath + ".target.node", "node");
          !s)
        return s;
    }
    for (size_t k = 0; k < anim.samplers.size(); ++k) {
      const std::string spath = path + indexed(".samplers", k);
      if (Status s = ref(anim.samplers[k].input, accessors, spath + ".input", "accessor", true); !s)
        return s;
      if (Status s = ref(anim.samplers[k].output, accessors, spath + ".output", "accessor", true);
          !s)
        return s;
    }
  }
  return {};
}

// Every accessor's bytes lie inside its bufferView and buffer:
// byteOffset + stride * (count - 1) + elementSize <= byteLength.
Status SceneBuilder::checkAccessors() const {
  for (size_t i = 0; i < model_.accessors.size(); ++i) {
    const tinygltf::Accessor& a = model_.accessors[i];
    const std::string path = indexed("accessors", i);
    size_t component = 0;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: component = 1; break;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: component = 2; break;
      case TINYGLTF_COMPONENT_TYPE_INT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT: component = 4; break;
      default:
        return fail(path + ".componentType " + std::to_string(a.componentType) +
                    " is not a glTF component type");
    }
    size_t components = 0;
    switch (a.type) {
      case TINYGLTF_TYPE_SCALAR: components = 1; break;
      case TINYGLTF_TYPE_VEC2: components = 2; break;
      case TINYGLTF_TYPE_VEC3: components = 3; break;
      case TINYGLTF_TYPE_VEC4: components = 4; break;
      case TINYGLTF_TYPE_MAT2: components = 4; break;
      case TINYGLTF_TYPE_MAT3: components = 9; break;
      case TINYGLTF_TYPE_MAT4: components = 16; break;
      default: return fail(path + ".type is not a glTF accessor type");
    }
    if (a.bufferView < 0) continue;
    const unsigned char* data = nullptr;
    size_t stride = 0;
    if (Status s = viewBytes(a.bufferView, a.byteOffset, a.count, components * component,
                             /*use_view_stride=*/true, path, data, stride);
        !s)
      return s;
  }
  return {};
}

// Images stored in a bufferView: tinygltf passes their bytes on unchecked;
// here the view is known to be in range, so the header can be read.
Status SceneBuilder::checkImages() const {
  for (size_t i = 0; i < model_.images.size(); ++i) {
    const tinygltf::Image& image = model_.images[i];
    if (image.bufferView < 0) continue;
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(image.bufferView)];
    const tinygltf::Buffer& buffer = model_.buffers[static_cast<size_t>(view.buffer)];
    const auto dims = imageDimensions(buffer.data.data() + view.byteOffset, view.byteLength);
    if (dims && uint64_t{dims->first} * dims->second > max_image_pixels_)
      return makeError(ErrorKind::Resource,
                       file_ + ": " + indexed("images", i) + " is " +
                           std::to_string(dims->first) + "x" + std::to_string(dims->second) +
                           " pixels, over the limit of " + std::to_string(max_image_pixels_));
  }
  return {};
}

// The extensions Tessera reads; others in extensionsUsed are ignored
// silently (glTF says a loader may), in extensionsRequired with a warning.
bool supportedExtension(const std::string& name) {
  return name == "KHR_lights_punctual" || name == "KHR_texture_transform" ||
         name == "KHR_materials_emissive_strength" || name == "KHR_mesh_quantization";
}

Status SceneBuilder::checkExtensions() {
  for (const std::string& name : model_.extensionsUsed)
    quantized_ = quantized_ || name == "KHR_mesh_quantization";
  for (const std::string& name : model_.extensionsRequired) {
    quantized_ = quantized_ || name == "KHR_mesh_quantization";
    // Compressed geometry cannot be read at all without the extension.
    if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression")
      return fail("requires extension " + name + " (compressed geometry), which is not supported");
    if (!supportedExtension(name))
      warn("requires extension " + name + ", which is not supported; it is ignored");
  }
  images_.assign(model_.images.size(), std::nullopt);
  texture_of_image_.assign(model_.images.size(), {-1, -1});
  return {};
}

// The image's pixels, decoded on first use (core/image_decode.h) and kept
// for the other textures and colour spaces that use it.
Status SceneBuilder::decodedImage(size_t image_index, const DecodedImage*& out) {
  std::optional<DecodedImage>& slot = images_[image_index];
  if (!slot) {
    const tinygltf::Image& image = model_.images[image_index];
    const std::string what = file_ + ": " + indexed("images", image_index);
    const unsigned char* bytes = nullptr;
    size_t size = 0;
    if (image.bufferView >= 0) {  // in range: checkIndices checked the view
      const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(image.bufferView)];
      bytes = model_.buffers[static_cast<size_t>(view.buffer)].data.data() + view.byteOffset;
      size = view.byteLength;
    } else if (image.as_is) {  // the encoded bytes checkImageWithoutDecoding kept
      bytes = image.image.data();
      size = image.image.size();
    }
    if (bytes == nullptr || size == 0)
      return makeError(ErrorKind::Scene, what + " has no image data (neither a uri nor a bufferView)");
    Expected<DecodedImage> decoded = decodeImage(bytes, size, max_image_pixels_, what);
    if (!decoded) return decoded.error();
    if (decoded->rgba.size() > budget_left_)
      return makeError(ErrorKind::Resource, what + " needs " +
                                                std::to_string(decoded->rgba.size() >> 20) +
                                                " MiB decoded, over the memory budget left");
    budget_left_ -= decoded->rgba.size();
    slot = std::move(*decoded);
  }
  out = &*slot;
  return {};
}

Status SceneBuilder::textureOf(size_t image_index, ColorSpace space, int32_t& out) {
  int32_t& cached = texture_of_image_[image_index][space == ColorSpace::Srgb ? 1 : 0];
  if (cached < 0) {
    const DecodedImage* image = nullptr;
    if (Status s = decodedImage(image_index, image); !s.ok()) return s;
    const uint64_t bytes = textureBytes(image->width, image->height);
    if (bytes > budget_left_)
      return makeError(ErrorKind::Resource,
                       file_ + ": " + indexed("images", image_index) + "'s mip chain needs " +
                           std::to_string(bytes >> 20) + " MiB, over the memory budget left");
    budget_left_ -= bytes;
    const tinygltf::Image& source = model_.images[image_index];
    cached = static_cast<int32_t>(scene_.textures.size());
    scene_.textures.push_back(std::make_shared<const Texture>(
        makeTexture(image->rgba.data(), image->width, image->height, space,
                    source.name.empty() ? source.uri : source.name)));
  }
  out = cached;
  return {};
}

Status SceneBuilder::textureRef(const tinygltf::TextureInfo& info, const std::string& path,
                                ColorSpace space, TextureRef& out) {
  return textureRef(info.index, info.texCoord, info.extensions, path, space, out);
}

// A material's textureInfo: its texture's image (decoded once) and sampler,
// the texcoord set and KHR_texture_transform.
Status SceneBuilder::textureRef(int index, int texcoord, const tinygltf::ExtensionMap& extensions,
                                const std::string& path, ColorSpace space, TextureRef& out) {
  out = TextureRef{};
  if (index < 0) return {};
  const tinygltf::Texture& texture = model_.textures[static_cast<size_t>(index)];
  const std::string texture_path = indexed("textures", static_cast<size_t>(index));
  UvTransform transform;
  const auto ext = extensions.find("KHR_texture_transform");
  if (ext != extensions.end()) {
    const Value& t = ext->second;
    const std::string ext_path = path + ".extensions.KHR_texture_transform";
    if (!t.IsObject()) return fail(ext_path + " must be a JSON object");
    auto pair = [&](const char* key, Vec2& v) -> Status {
      if (!t.Has(key)) return {};
      const Value& a = t.Get(key);
      if (!a.IsArray() || a.ArrayLen() != 2 || !a.Get(0).IsNumber() || !a.Get(1).IsNumber() ||
          !finiteFloat(a.Get(0).GetNumberAsDouble()) || !finiteFloat(a.Get(1).GetNumberAsDouble()))
        return fail(ext_path + "." + key + " must be an array of 2 finite numbers");
      v = Vec2(static_cast<float>(a.Get(0).GetNumberAsDouble()),
               static_cast<float>(a.Get(1).GetNumberAsDouble()));
      return {};
    };
    if (Status s = pair("offset", transform.offset); !s.ok()) return s;
    if (Status s = pair("scale", transform.scale); !s.ok()) return s;
    if (t.Has("rotation")) {
      const Value& r = t.Get("rotation");
      if (!r.IsNumber() || !finiteFloat(r.GetNumberAsDouble()))
        return fail(ext_path + ".rotation must be a finite number");
      transform.rotation = static_cast<float>(r.GetNumberAsDouble());
    }
    if (t.Has("texCoord")) {  // overrides the textureInfo's own
      const Value& c = t.Get("texCoord");
      if (!c.IsNumber() || c.GetNumberAsDouble() < 0.0 ||
          c.GetNumberAsDouble() != std::floor(c.GetNumberAsDouble()))
        return fail(ext_path + ".texCoord must be an integer >= 0");
      texcoord = static_cast<int>(std::min(c.GetNumberAsDouble(), 1e6));
    }
  }
  if (texcoord < 0) return fail(path + ".texCoord must be >= 0");
  if (texcoord > 1) {
    warn(path + " uses TEXCOORD_" + std::to_string(texcoord) +
         "; only TEXCOORD_0 and TEXCOORD_1 are read, so the texture is ignored");
    return {};
  }
  if (texture.source < 0) {
    warn(texture_path + " has no image in a format Tessera reads (PNG, JPEG); it is ignored");
    return {};
  }
  Sampler sampler;
  if (texture.sampler >= 0) {
    const tinygltf::Sampler& source = model_.samplers[static_cast<size_t>(texture.sampler)];
    const std::string sampler_path = indexed("samplers", static_cast<size_t>(texture.sampler));
    auto wrap = [&](int mode, const char* field, Wrap& w) -> Status {
      switch (mode) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT: w = Wrap::Repeat; return {};
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: w = Wrap::ClampToEdge; return {};
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: w = Wrap::MirroredRepeat; return {};
        default:
          return fail(sampler_path + "." + field + " " + std::to_string(mode) +
                      " is not 10497, 33071 or 33648");
      }
    };
    if (Status s = wrap(source.wrapS, "wrapS", sampler.wrap_s); !s.ok()) return s;
    if (Status s = wrap(source.wrapT, "wrapT", sampler.wrap_t); !s.ok()) return s;
    switch (source.magFilter) {
      case -1:
      case TINYGLTF_TEXTURE_FILTER_LINEAR: sampler.mag = Filter::Linear; break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST: sampler.mag = Filter::Nearest; break;
      default:
        return fail(sampler_path + ".magFilter " + std::to_string(source.magFilter) +
                    " is not 9728 or 9729");
    }
    // An absent minFilter gets trilinear filtering (SCENES.md).
    switch (source.minFilter) {
      case -1:
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
        sampler = Sampler{sampler.wrap_s, sampler.wrap_t, sampler.mag, Filter::Linear, true,
                          Filter::Linear};
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST:
        sampler.min = Filter::Nearest;
        sampler.mipmaps = false;
        break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR:
        sampler.min = Filter::Linear;
        sampler.mipmaps = false;
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        sampler.min = Filter::Nearest;
        sampler.mip = Filter::Nearest;
        break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
        sampler.min = Filter::Linear;
        sampler.mip = Filter::Nearest;
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
        sampler.min = Filter::Nearest;
        sampler.mip = Filter::Linear;
        break;
      default:
        return fail(sampler_path + ".minFilter " + std::to_string(source.minFilter) +
                    " is not a glTF filter (9728, 9729, 9984..9987)");
    }
  }
  if (Status s = textureOf(static_cast<size_t>(texture.source), space, out.texture); !s.ok())
    return s;
  out.texcoord = static_cast<uint8_t>(texcoord);
  out.sampler = sampler;
  out.transform = transform;
  return {};
}

Status SceneBuilder::convertMaterial(size_t index, Material& out) {
  const tinygltf::Material& source = model_.materials[index];
  const std::string path = indexed("materials", index);
  const tinygltf::PbrMetallicRoughness& pbr = source.pbrMetallicRoughness;

  Vec3 base(1.0f);
  float base_alpha = 1.0f;
  if (pbr.baseColorFactor.size() >= 3)
    base =
        Vec3(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
             static_cast<float>(pbr.baseColorFactor[2]));
  if (pbr.baseColorFactor.size() == 4) {
    if (!finiteFloat(pbr.baseColorFactor[3]))
      return fail(path + " has a factor that is not a finite number");
    base_alpha = static_cast<float>(pbr.baseColorFactor[3]);
  }
  Vec3 emission(0.0f);
  if (source.emissiveFactor.size() == 3)
    emission = Vec3(static_cast<float>(source.emissiveFactor[0]),
                    static_cast<float>(source.emissiveFactor[1]),
                    static_cast<float>(source.emissiveFactor[2]));
  if (!isFinite(base) || !isFinite(emission) || !finiteFloat(pbr.metallicFactor) ||
      !finiteFloat(pbr.roughnessFactor))
    return fail(path + " has a factor that is not a finite number");

  // KHR_materials_emissive_strength scales the emissive factor (and so the
  // texture) beyond 1.
  const auto strength = source.extensions.find("KHR_materials_emissive_strength");
  if (strength != source.extensions.end()) {
    const Value& v = strength->second;
    const std::string ext_path = path + ".extensions.KHR_materials_emissive_strength";
    if (!v.IsObject()) return fail(ext_path + " must be a JSON object");
    if (v.Has("emissiveStrength")) {
      const Value& e = v.Get("emissiveStrength");
      if (!e.IsNumber() || !finiteFloat(e.GetNumberAsDouble()) || e.GetNumberAsDouble() < 0.0)
        return fail(ext_path + ".emissiveStrength must be a finite number >= 0");
      emission *= static_cast<float>(e.GetNumberAsDouble());
      if (!isFinite(emission)) return fail(ext_path + ".emissiveStrength overflows the emission");
    }
  }
  out = fromMetallicRoughness(base, pbr.metallicFactor, pbr.roughnessFactor, emission);
  out.name = source.name;
  out.base_color = Vec4(base, base_alpha);
  if (Status s = textureRef(pbr.baseColorTexture, path + ".pbrMetallicRoughness.baseColorTexture",
                            ColorSpace::Srgb, out.base_color_texture);
      !s.ok())
    return s;
  if (Status s = textureRef(pbr.metallicRoughnessTexture,
                            path + ".pbrMetallicRoughness.metallicRoughnessTexture",
                            ColorSpace::Linear, out.metallic_roughness_texture);
      !s.ok())
    return s;
  if (Status s = textureRef(source.emissiveTexture, path + ".emissiveTexture", ColorSpace::Srgb,
                            out.emissive_texture);
      !s.ok())
    return s;
  if (Status s = textureRef(source.normalTexture.index, source.normalTexture.texCoord,
                            source.normalTexture.extensions, path + ".normalTexture",
                            ColorSpace::Linear, out.normal_texture);
      !s.ok())
    return s;
  if (!finiteFloat(source.normalTexture.scale))
    return fail(path + ".normalTexture.scale must be a finite number");
  out.normal_scale = static_cast<float>(source.normalTexture.scale);

  const Value* phong = nullptr;
  if (Status s = phongObject(source.extras, path, phong); !s.ok()) return s;
  if (phong != nullptr) {
    // Each field present overrides its own coefficient only.
    std::optional<Vec3> triple;
    const std::tuple<const char*, Vec3*, PhongField> fields[] = {
        {"ambient", &out.ambient, kPhongAmbient},
        {"diffuse", &out.diffuse, kPhongDiffuse},
        {"specular", &out.specular, kPhongSpecular},
        {"emission", &out.emission, kPhongEmission}};
    for (const auto& [key, target, bit] : fields) {
      if (Status s = readTriple(*phong, key, path, triple); !s.ok()) return s;
      if (triple) {
        *target = *triple;
        out.phong_fixed |= bit;
      }
    }
    std::optional<double> shininess;
    if (Status s = readNumber(*phong, "shininess", path, shininess); !s.ok()) return s;
    if (shininess) {
      if (*shininess < 0.0) return fail(path + ".extras.phong.shininess must be >= 0");
      out.shininess = static_cast<float>(*shininess);
      out.phong_fixed |= kPhongShininess;
    }
  }

  out.double_sided = source.doubleSided;
  if (source.alphaMode == "MASK") {
    out.alpha_mode = AlphaMode::Mask;
  } else if (source.alphaMode == "BLEND") {
    out.alpha_mode = AlphaMode::Blend;
    warn(path + " has alphaMode BLEND; Tessera draws it opaque");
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
  if (attribute("TEXCOORD_1") >= 0) {
    if (Status s = readVectors("TEXCOORD_1", AccessorUse::TexCoord, vertex_count, out.texcoords1);
        !s.ok())
      return s;
  }
  if (attribute("COLOR_0") >= 0) {
    if (Status s = readVectors("COLOR_0", AccessorUse::Color, vertex_count, out.colors); !s.ok())
      return s;
  }
  const bool has_tangents = attribute("TANGENT") >= 0;
  if (has_tangents) {
    if (Status s = readVectors("TANGENT", AccessorUse::Tangent, vertex_count, out.tangents);
        !s.ok())
      return s;
    for (Vec4& t : out.tangents) {  // unit xyz, w = +-1 (quantized files round)
      const float len = glm::length(Vec3(t));
      t = len > 0.0f ? Vec4(Vec3(t) / len, t.w < 0.0f ? -1.0f : 1.0f) : Vec4(1, 0, 0, 1);
    }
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
  // A normal map needs a tangent frame: computed from the texcoord set it uses.
  const Material& material = scene_.materials[out.material];
  if (material.normal_texture.valid() && !has_tangents)
    computeTangents(out, material.normal_texture.texcoord);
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
  Camera camera;
  if (Status s = makeCamera(node_index, world, camera); !s.ok()) return s;
  scene_.camera = std::move(camera);
  return {};
}

Status SceneBuilder::makeCamera(size_t node_index, const glm::dmat4& world,
                                Camera& out) const {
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
  out = std::move(camera);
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
    // The lowest node index wins, whatever the traversal order; every one
    // is kept for --camera.
    if (camera_node_ < 0 || static_cast<int>(node_index) < camera_node_) {
      camera_node_ = static_cast<int>(node_index);
      camera_world_ = world;
    }
    camera_nodes_.emplace_back(static_cast<int>(node_index), world);
  }
  return addLight(node_index, world);
}

Status SceneBuilder::build(const LoadOptions& options, const std::string& fallback_name,
                           Scene& scene) {
  if (Status s = checkAsset(); !s.ok()) return s;
  if (Status s = checkIndices(); !s.ok()) return s;
  if (Status s = checkAccessors(); !s.ok()) return s;
  if (Status s = checkImages(); !s.ok()) return s;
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
  std::sort(camera_nodes_.begin(), camera_nodes_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [node, world] : camera_nodes_) {
    Camera camera;
    if (Status s = makeCamera(static_cast<size_t>(node), world, camera); !s.ok()) return s;
    scene_.cameras.push_back(std::move(camera));
    scene_.camera_indices.push_back(model_.nodes[static_cast<size_t>(node)].camera);
  }
  if (camera_node_ >= 0) {
    if (Status s = setCamera(static_cast<size_t>(camera_node_), camera_world_); !s.ok()) return s;
  }
  scene = std::move(scene_);
  return {};
}

}  // namespace

Expected<LoadedScene> loadGltfFromMemory(const unsigned char* data, size_t size,
                                         const std::string& name,
                                         const std::filesystem::path& folder,
                                         const LoadOptions& options) {
  const std::string& file = name;
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Scene, file + ": " + problem);
  };
  const uint64_t budget = resolveMemoryBudget(options.memory_budget);
  std::string extension = std::filesystem::path(name).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });

  // The content decides, not the extension: a .glb starts with "glTF".
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  if (size < 4 && extension == ".glb") return fail("truncated: too short for a binary glTF file");
  const unsigned char first = size > 0 ? data[0] : 0;
  const bool looks_like_json = first == '{' || first == ' ' || first == '\n' || first == '\r' ||
                               first == '\t' || first == 0xEF;  // UTF-8 BOM
  if (!binary && extension == ".glb" && !looks_like_json)
    return fail("not a binary glTF file (the first 4 bytes are not the magic \"glTF\")");
  if (size == 0) return fail("the file is empty");
  // tinygltf takes an unsigned int size; GLB cannot address more anyway.
  if (size > UINT32_MAX) return makeError(ErrorKind::Resource, file + ": larger than 4 GiB");

  uint64_t json_bytes = size;
  if (binary) {
    // The 12-byte header and the JSON chunk's 8-byte header (glTF 2.0 4.4).
    if (size < 20)
      return fail("truncated: " + std::to_string(size) +
                  " bytes, too short for the 20-byte binary glTF header");
    uint32_t version = 0, length = 0, json_length = 0;
    std::memcpy(&version, data + 4, 4);
    std::memcpy(&length, data + 8, 4);
    std::memcpy(&json_length, data + 12, 4);
    if (version != 2)
      return fail("binary glTF version " + std::to_string(version) + "; only version 2 is supported");
    if (length > size)
      return fail("truncated: the header says " + std::to_string(length) + " bytes, the file has " +
                  std::to_string(size));
    if (length < 20 || uint64_t{json_length} + 20 > length)
      return fail("the binary glTF header's length " + std::to_string(length) +
                  " does not hold its JSON chunk of " + std::to_string(json_length) + " bytes");
    json_bytes = json_length;
  }
  // The parsed JSON and the buffers decoded from it are held at once.
  const uint64_t held = json_bytes * kJsonBytesFactor + size;
  if (json_bytes > budget / kJsonBytesFactor || held > budget)
    return makeError(ErrorKind::Resource,
                     file + ": " + std::to_string(json_bytes) +
                         " bytes of JSON would need about " + std::to_string(held >> 20) +
                         " MiB to parse, over the memory budget of " +
                         std::to_string(budget >> 20) + " MiB");

  std::error_code ec;
  std::filesystem::path base = std::filesystem::absolute(folder.empty() ? "." : folder, ec);
  if (ec) return fail("cannot resolve the scene's folder: " + ec.message());
  const PathPolicy policy(base, options.allowed_paths);
  LoadContext ctx;
  ctx.file = file;
  ctx.policy = &policy;
  ctx.base = base.string();
  if (ctx.base.empty() || ctx.base.back() != '/') ctx.base += '/';
  ctx.max_file_bytes = options.max_file_bytes;
  ctx.budget_left = budget - held;
  ctx.max_image_pixels = options.max_image_pixels;

  try {
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(&checkImageWithoutDecoding, &ctx);
    gltf.SetFsCallbacks(
        tinygltf::FsCallbacks{&fileExists, &expandFilePath, &readWholeFile, &writeWholeFile, &ctx});
    tinygltf::Model model;
    std::string err, warn;
    const unsigned int length = static_cast<unsigned int>(size);
    // tinygltf's base_dir is joined to URIs as text; the trailing '/' is kept
    // so that the prefix expandFilePath strips is exactly ctx.base.
    const bool ok = binary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, data, length, ctx.base)
                           : gltf.LoadASCIIFromString(&model, &err, &warn,
                                                      reinterpret_cast<const char*>(data), length,
                                                      ctx.base);
    // Our own refusals (a path outside the folder, a size limit) say more
    // than what tinygltf makes of them.
    if (ctx.refusal) return *ctx.refusal;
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

    SceneBuilder builder(file, model, loaded.warnings, options.max_image_pixels, ctx.budget_left);
    if (Status s = builder.build(options, std::filesystem::path(name).stem().string(),
                                 loaded.scene);
        !s.ok())
      return s.error();
    return loaded;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorKind::Resource, file + ": out of memory while loading");
  } catch (const std::exception& e) {
    // tinygltf and its JSON parser may throw on malformed input.
    return fail(oneLine(e.what()));
  }
}

Expected<Camera> selectCamera(const Scene& scene, const std::string& index_or_name) {
  const bool numeric = !index_or_name.empty() &&
                       std::all_of(index_or_name.begin(), index_or_name.end(),
                                   [](unsigned char c) { return std::isdigit(c) != 0; });
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const bool match =
        numeric ? i < scene.camera_indices.size() &&
                      std::to_string(scene.camera_indices[i]) == index_or_name
                : scene.cameras[i].name == index_or_name;
    if (match) return scene.cameras[i];
  }
  std::string known;
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    if (!known.empty()) known += ", ";
    known += std::to_string(i < scene.camera_indices.size() ? scene.camera_indices[i] : -1) +
             " \"" + scene.cameras[i].name + "\"";
  }
  return makeError(ErrorKind::Usage,
                   "no camera " + std::string(numeric ? "" : "named ") + "\"" + index_or_name +
                       "\" in the scene (" +
                       (known.empty() ? std::string("it has no cameras") : "it has " + known) +
                       "; \"default\" frames the scene)");
}

Expected<LoadedScene> loadGltf(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  const uint64_t budget = resolveMemoryBudget(options.memory_budget);
  Expected<std::vector<unsigned char>> bytes =
      readFileLimited(path, std::min(options.max_file_bytes, budget));
  if (!bytes) return bytes.error();
  return loadGltfFromMemory(bytes->data(), bytes->size(), file, path.parent_path(), options);
}

}  // namespace tessera
