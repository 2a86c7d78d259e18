// Checks of the parsed model before anything is built from it: the asset
// version, every index into another array, accessor bounds, images and
// required extensions.
#include "scene/gltf_builder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <span>

namespace tessera::gltf {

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
  // Nodes scale with the light count: their paths are built for an error only.
  auto exists = [](int index, size_t size, bool required) {
    return (index == -1 && !required) || (index >= 0 && static_cast<size_t>(index) < size);
  };
  const size_t nodes = records_.nodes.size();
  for (size_t i = 0; i < nodes; ++i) {
    const NodeRecord& node = records_.nodes[i];
    if (!exists(node.mesh, model_.meshes.size(), false))
      return ref(node.mesh, model_.meshes.size(), indexed("nodes", i) + ".mesh", "mesh");
    if (!exists(node.camera, model_.cameras.size(), false))
      return ref(node.camera, model_.cameras.size(), indexed("nodes", i) + ".camera", "camera");
    if (!exists(node.skin, model_.skins.size(), false))
      return ref(node.skin, model_.skins.size(), indexed("nodes", i) + ".skin", "skin");
    const std::span<const int> children = records_.childrenOf(node);
    for (size_t c = 0; c < children.size(); ++c)
      if (!exists(children[c], nodes, true))
        return ref(children[c], nodes, indexed("nodes", i) + indexed(".children", c), "node",
                   true);
    if (node.light_ref != LightRef::None) {
      const double light = node.light;
      if (node.light_ref != LightRef::Number)
        return fail(indexed("nodes", i) + ".extensions.KHR_lights_punctual.light" +
                    " must be a light index");
      if (!(light >= 0.0) || light != std::floor(light) ||
          light >= static_cast<double>(records_.lights.size()))
        return fail(indexed("nodes", i) + ".extensions.KHR_lights_punctual.light" +
                    " refers to light " + std::to_string(light) +
                    ", which does not exist (the file has " +
                    std::to_string(records_.lights.size()) + ")");
    }
  }
  for (size_t i = 0; i < model_.scenes.size(); ++i)
    for (size_t k = 0; k < model_.scenes[i].nodes.size(); ++k)
      if (!exists(model_.scenes[i].nodes[k], nodes, true))
        return ref(model_.scenes[i].nodes[k], nodes, indexed("scenes", i) + indexed(".nodes", k),
                   "node", true);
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

}  // namespace tessera::gltf
