// The node hierarchy: local matrices, meshes and their instances, and the
// traversal of the chosen scene.
#include "scene/gltf_builder.h"

#include <algorithm>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace tessera::gltf {

// glTF nodes must form disjoint trees. Checked once for all nodes, so the
// traversal below can neither loop nor revisit a subtree.
Status SceneBuilder::checkHierarchy() {
  const size_t n = records_.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i) {
    for (int child : records_.childrenOf(records_.nodes[i])) {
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
  const NodeRecord& node = records_.nodes[node_index];
  // The path is built for an error only: a file may have millions of nodes.
  auto path = [&] { return indexed("nodes", node_index); };
  const std::span<const double> matrix = records_.of(node.matrix);
  if (!matrix.empty()) {
    if (matrix.size() != 16) return fail(path() + ".matrix must have 16 numbers");
    out = glm::make_mat4(matrix.data());  // both column-major
  } else {
    const std::span<const double> translation = records_.of(node.translation);
    const std::span<const double> rotation = records_.of(node.rotation);
    const std::span<const double> scale = records_.of(node.scale);
    glm::dvec3 t(0.0), s(1.0);
    glm::dquat r(1.0, 0.0, 0.0, 0.0);  // glm's constructor order is (w, x, y, z)
    if (!translation.empty()) {
      if (translation.size() != 3) return fail(path() + ".translation must have 3 numbers");
      t = glm::make_vec3(translation.data());
    }
    if (!rotation.empty()) {
      if (rotation.size() != 4) return fail(path() + ".rotation must have 4 numbers");
      // glTF stores x, y, z, w.
      r = glm::dquat(rotation[3], rotation[0], rotation[1], rotation[2]);
      const double length = glm::length(r);
      if (!(length > 0.0) || !std::isfinite(length))
        return fail(path() + ".rotation is not a rotation quaternion");
      r /= length;  // exporters round; an unnormalized quaternion would also scale
    }
    if (!scale.empty()) {
      if (scale.size() != 3) return fail(path() + ".scale must have 3 numbers");
      s = glm::make_vec3(scale.data());
    }
    glm::dmat4 m = glm::mat4_cast(r);
    m[0] *= s.x;
    m[1] *= s.y;
    m[2] *= s.z;
    m[3] = glm::dvec4(t, 1.0);
    out = m;  // T * R * S
  }
  if (!finite(out)) return fail(path() + " has a transform that is not finite");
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

  // Animation: morph targets, JOINTS_n / WEIGHTS_n (gltf_skins.cpp).
  if (Status s = readMorphAndSkin(mesh_index, primitive_index, out); !s.ok()) return s;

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

Status SceneBuilder::visitNode(size_t node_index, const glm::dmat4& world) {
  const NodeRecord& node = records_.nodes[node_index];
  auto path = [&] { return indexed("nodes", node_index); };
  if (node.mesh >= 0) {
    if (static_cast<size_t>(node.mesh) >= model_.meshes.size())
      return fail(path() + ".mesh refers to mesh " + std::to_string(node.mesh) +
                  ", which does not exist");
    const size_t first = scene_.instances.size();
    if (Status s = instancesOf(static_cast<size_t>(node.mesh), world); !s.ok()) return s;
    for (size_t i = first; i < scene_.instances.size(); ++i)
      node_instances_[node_index].push_back(static_cast<uint32_t>(i));  // for animation
  }
  if (node.camera >= 0) {
    if (static_cast<size_t>(node.camera) >= model_.cameras.size())
      return fail(path() + ".camera refers to camera " + std::to_string(node.camera) +
                  ", which does not exist");
    // The lowest node index wins, whatever the traversal order; every one
    // is kept for --camera.
    if (camera_node_ < 0 || static_cast<int>(node_index) < camera_node_) {
      camera_node_ = static_cast<int>(node_index);
      camera_world_ = world;
    }
    camera_nodes_.emplace_back(static_cast<int>(node_index), world);
  }
  const size_t first_light = scene_.lights.size();
  if (Status s = addLight(node_index, world); !s.ok()) return s;
  for (size_t i = first_light; i < scene_.lights.size(); ++i)
    node_lights_[node_index].push_back(static_cast<uint32_t>(i));  // for animation
  return {};
}

Status SceneBuilder::build(const LoadOptions& options, const std::string& fallback_name,
                           Scene& scene) {
  if (Status s = checkAsset(); !s.ok()) return s;
  // First: a KHR_animation_pointer file is refused by name (gltf_animation.cpp).
  if (Status s = checkAnimationExtensions(); !s.ok()) return s;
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
    std::vector<bool> is_child(records_.nodes.size(), false);
    for (const NodeRecord& node : records_.nodes)
      for (int child : records_.childrenOf(node)) is_child[static_cast<size_t>(child)] = true;
    for (size_t i = 0; i < records_.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
    scene_.name = fallback_name;
  } else {
    if (static_cast<size_t>(scene_index) >= model_.scenes.size())
      return fail("scene " + std::to_string(scene_index) + " does not exist (the file has " +
                  std::to_string(model_.scenes.size()) + " scenes)");
    const tinygltf::Scene& source = model_.scenes[static_cast<size_t>(scene_index)];
    for (int root : source.nodes) {
      if (root < 0 || static_cast<size_t>(root) >= records_.nodes.size())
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
  node_instances_.assign(records_.nodes.size(), {});
  node_lights_.assign(records_.nodes.size(), {});
  // At most one light per node: the lights are stored without regrowing.
  size_t light_nodes = 0;
  for (const NodeRecord& node : records_.nodes) light_nodes += node.light_ref != LightRef::None;
  scene_.lights.reserve(light_nodes);
  adviseHugePages(scene_.lights.data(), light_nodes * sizeof(Light));
  // Depth first, children in file order; iterative so deep chains cannot
  // exhaust the stack.
  // One root at a time: a file of many lights has as many roots.
  std::vector<std::pair<int, glm::dmat4>> stack;
  for (const int root : roots) {
    stack.emplace_back(root, glm::dmat4(1.0));
    while (!stack.empty()) {
      const auto [node_index, parent_world] = stack.back();
      stack.pop_back();
      const size_t n = static_cast<size_t>(node_index);
      glm::dmat4 local;
      if (Status s = localMatrix(n, local); !s.ok()) return s;
      const glm::dmat4 world = parent_world * local;
      if (!finite(world))
        return fail(indexed("nodes", n) + " has a world transform that overflows");
      if (Status s = visitNode(n, world); !s.ok()) return s;
      const std::span<const int> children = records_.childrenOf(records_.nodes[n]);
      for (auto it = children.rbegin(); it != children.rend(); ++it) stack.emplace_back(*it, world);
    }
  }
  std::sort(camera_nodes_.begin(), camera_nodes_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [node, world] : camera_nodes_) {
    Camera camera;
    if (Status s = makeCamera(static_cast<size_t>(node), world, camera); !s.ok()) return s;
    scene_.cameras.push_back(std::move(camera));
    scene_.camera_indices.push_back(records_.nodes[static_cast<size_t>(node)].camera);
  }
  if (camera_node_ >= 0) {
    if (Status s = setCamera(static_cast<size_t>(camera_node_), camera_world_); !s.ok()) return s;
  }
  // Animation (gltf_skins.cpp, gltf_animation.cpp): the hierarchy, skins, animations.
  if (Status s = buildHierarchy(roots); !s.ok()) return s;
  if (Status s = convertSkins(); !s.ok()) return s;
  if (Status s = convertAnimations(); !s.ok()) return s;
  scene = std::move(scene_);
  return {};
}

}  // namespace tessera::gltf
