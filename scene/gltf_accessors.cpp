// Typed reads of accessor data: bounds-checked views of buffer bytes,
// component decoding and normalization, sparse substitution.
#include "scene/gltf_builder.h"

#include <cstring>

#include <glm/gtc/type_ptr.hpp>

namespace tessera::gltf {

// An accessor without a bufferView is all zeros (plus sparse values); without
// this cap its `count` alone could ask for any amount of memory.
constexpr size_t kMaxElementsWithoutView = size_t{1} << 24;

int componentCount(AccessorUse use) {
  switch (use) {
    case AccessorUse::Vec3Float: return 3;
    case AccessorUse::TexCoord: return 2;
    case AccessorUse::Index: return 1;
    case AccessorUse::Tangent: return 4;
    case AccessorUse::Color: return 4;
    case AccessorUse::KeyTimes: return 1;
    case AccessorUse::KeyRotation: return 4;
    case AccessorUse::KeyWeights: return 1;
    case AccessorUse::InverseBind: return 16;
    case AccessorUse::Joints: return 4;
    case AccessorUse::JointWeights: return 4;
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
    case AccessorUse::KeyTimes: return TINYGLTF_TYPE_SCALAR;
    case AccessorUse::KeyRotation: return TINYGLTF_TYPE_VEC4;
    case AccessorUse::KeyWeights: return TINYGLTF_TYPE_SCALAR;
    case AccessorUse::InverseBind: return TINYGLTF_TYPE_MAT4;
    case AccessorUse::Joints: return TINYGLTF_TYPE_VEC4;
    case AccessorUse::JointWeights: return TINYGLTF_TYPE_VEC4;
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
    case AccessorUse::KeyTimes:
    case AccessorUse::InverseBind: return is_float;
    case AccessorUse::KeyRotation:
    case AccessorUse::KeyWeights: return is_float || (normalized && small_int);
    case AccessorUse::Joints: return unsigned_small && !normalized;
    case AccessorUse::JointWeights: return is_float || (normalized && unsigned_small);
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
    case AccessorUse::KeyTimes:
    case AccessorUse::InverseBind: return "FLOAT (5126)";
    case AccessorUse::KeyRotation:
    case AccessorUse::KeyWeights: return "FLOAT, or a normalized 8/16-bit integer";
    case AccessorUse::Joints: return "UNSIGNED_BYTE or UNSIGNED_SHORT (not normalized)";
    case AccessorUse::JointWeights: return "FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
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

// The component types buildMesh reads (gltf_nodes.cpp): float vectors, indices.
template Status SceneBuilder::readAccessor(int, const std::string&, AccessorUse,
                                           std::vector<float>&, size_t&) const;
template Status SceneBuilder::readAccessor(int, const std::string&, AccessorUse,
                                           std::vector<uint32_t>&, size_t&) const;

}  // namespace tessera::gltf
