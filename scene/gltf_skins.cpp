// What animation needs besides the animations themselves: the node
// hierarchy kept next to the flattened instances, skins (joints and inverse
// bind matrices), and per primitive its morph targets and JOINTS_n /
// WEIGHTS_n. Every index and count is checked; errors name the JSON path.
#include "scene/gltf_builder.h"

#include <algorithm>
#include <span>

#include <glm/gtc/type_ptr.hpp>

namespace tessera::gltf {

size_t SceneBuilder::morphTargetCount(size_t mesh_index) const {
  const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
  return mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
}

Status SceneBuilder::readMorphAndSkin(size_t mesh_index, size_t primitive_index, Mesh& out) {
  const tinygltf::Mesh& source = model_.meshes[mesh_index];
  const tinygltf::Primitive& primitive = source.primitives[primitive_index];
  const std::string path = indexed("meshes", mesh_index) + indexed(".primitives", primitive_index);
  const size_t vertex_count = out.positions.size();

  // One accessor of float vectors (components of T), one element per vertex.
  auto readPerVertex = [&](int accessor, const std::string& user, AccessorUse use, auto& result) {
    std::vector<float> values;
    size_t count = 0;
    if (Status s = readAccessor(accessor, user, use, values, count); !s.ok()) return s;
    if (count != vertex_count)
      return Status(fail(user + " has " + std::to_string(count) + " elements, but POSITION has " +
                         std::to_string(vertex_count)));
    const size_t components = static_cast<size_t>(componentCount(use));
    result.resize(count);
    for (size_t i = 0; i < count; ++i)
      for (size_t c = 0; c < components; ++c) {
        const float v = values[i * components + c];
        if (!std::isfinite(v))
          return Status(fail(user + " element " + std::to_string(i) + " is not finite"));
        result[i][static_cast<int>(c)] = v;
      }
    return Status();
  };

  // Morph targets: every primitive of a mesh has the same number (glTF 2.0 3.7.2.2).
  const size_t targets = morphTargetCount(mesh_index);
  if (primitive.targets.size() != targets)
    return fail(path + ".targets has " + std::to_string(primitive.targets.size()) +
                " morph targets, but " + indexed("meshes", mesh_index) + ".primitives[0] has " +
                std::to_string(targets));
  out.morph_targets.assign(targets, MorphTarget{});
  for (size_t t = 0; t < targets; ++t) {
    const std::string tpath = path + indexed(".targets", t);
    for (const auto& [name, accessor] : primitive.targets[t]) {
      if (name == "POSITION") {
        if (Status s = readPerVertex(accessor, tpath + ".POSITION", AccessorUse::Vec3Float,
                                     out.morph_targets[t].positions);
            !s.ok())
          return s;
      } else if (name == "NORMAL") {
        if (Status s = readPerVertex(accessor, tpath + ".NORMAL", AccessorUse::Vec3Float,
                                     out.morph_targets[t].normals);
            !s.ok())
          return s;
      }  // TANGENT and others: not used
    }
  }
  if (!source.weights.empty()) {
    if (source.weights.size() != targets)
      return fail(indexed("meshes", mesh_index) + ".weights has " +
                  std::to_string(source.weights.size()) + " weights for " +
                  std::to_string(targets) + " morph targets");
    out.morph_weights.clear();
    for (size_t k = 0; k < source.weights.size(); ++k) {
      if (!finiteFloat(source.weights[k]))
        return fail(indexed("meshes", mesh_index) + indexed(".weights", k) + " is not finite");
      out.morph_weights.push_back(static_cast<float>(source.weights[k]));
    }
  }

  // JOINTS_n / WEIGHTS_n, n = 0, 1: up to 8 influences.
  auto attribute = [&](const std::string& name) {
    const auto it = primitive.attributes.find(name);
    return it == primitive.attributes.end() ? -1 : it->second;
  };
  std::vector<std::array<uint16_t, 4>>* joints[2] = {&out.joints0, &out.joints1};
  std::vector<Vec4>* weights[2] = {&out.joint_weights0, &out.joint_weights1};
  for (int set = 0; set < 2; ++set) {
    const std::string jname = "JOINTS_" + std::to_string(set);
    const std::string wname = "WEIGHTS_" + std::to_string(set);
    const int ja = attribute(jname), wa = attribute(wname);
    if (ja < 0 && wa < 0) continue;
    if (ja < 0 || wa < 0)
      return fail(path + ".attributes has " + (ja < 0 ? wname : jname) + " without " +
                  (ja < 0 ? jname : wname));
    if (set == 1 && out.joints0.empty())
      return fail(path + ".attributes has JOINTS_1 without JOINTS_0");
    const std::string jpath = path + ".attributes." + jname;
    std::vector<uint32_t> indices;
    size_t count = 0;
    if (Status s = readAccessor(ja, jpath, AccessorUse::Joints, indices, count); !s.ok()) return s;
    if (count != vertex_count)
      return fail(jpath + " has " + std::to_string(count) + " elements, but POSITION has " +
                  std::to_string(vertex_count));
    joints[set]->resize(count);
    for (size_t i = 0; i < count; ++i)
      for (size_t c = 0; c < 4; ++c)
        (*joints[set])[i][c] = static_cast<uint16_t>(std::min<uint32_t>(indices[i * 4 + c], 65535));
    if (Status s = readPerVertex(wa, path + ".attributes." + wname, AccessorUse::JointWeights,
                                 *weights[set]);
        !s.ok())
      return s;
    for (size_t i = 0; i < vertex_count; ++i) {
      const Vec4& w = (*weights[set])[i];
      if (w.x < 0.0f || w.y < 0.0f || w.z < 0.0f || w.w < 0.0f)
        return fail(path + ".attributes." + wname + " element " + std::to_string(i) +
                    " has a negative weight");
    }
  }
  if (attribute("JOINTS_2") >= 0 || attribute("WEIGHTS_2") >= 0)
    warn(path + " has JOINTS_2/WEIGHTS_2; only 8 influences (sets 0 and 1) are used");
  // Weights sum to 1 (glTF 2.0 3.7.3.3 asks it; exporters round): normalized
  // here once, so skinning need not.
  for (size_t i = 0; i < out.joint_weights0.size(); ++i) {
    Vec4& w0 = out.joint_weights0[i];
    const float sum = w0.x + w0.y + w0.z + w0.w +
                      (out.joint_weights1.empty()
                           ? 0.0f
                           : out.joint_weights1[i].x + out.joint_weights1[i].y +
                                 out.joint_weights1[i].z + out.joint_weights1[i].w);
    if (!(sum > 0.0f) || !std::isfinite(sum)) continue;  // no influence: the vertex stays put
    w0 /= sum;
    if (!out.joint_weights1.empty()) out.joint_weights1[i] /= sum;
  }
  return {};
}

// The hierarchy next to the flattened data: every node with its TRS (or
// matrix), parent and children, what it placed in the traversal, and its
// bind-pose world matrix (computed as the traversal did, so equal to it).
Status SceneBuilder::buildHierarchy(const std::vector<int>& roots) {
  const size_t n = records_.nodes.size();
  std::vector<Node>& nodes = scene_.nodes;
  // Built in place, once, in huge pages (scene/load_memory.h): 262,144
  // nodes are 128 MB.
  nodes.clear();
  nodes.reserve(n);
  adviseHugePages(nodes.data(), n * sizeof(Node));
  for (size_t i = 0; i < n; ++i) {
    const NodeRecord& source = records_.nodes[i];
    Node& node = nodes.emplace_back();
    // The path is built for an error only: a file may have millions of nodes.
    auto path = [&] { return indexed("nodes", i); };
    node.name = source.name;
    for (int child : records_.childrenOf(source))
      node.children.push_back(static_cast<uint32_t>(child));  // checked by checkHierarchy
    glm::dmat4 local;
    if (Status s = localMatrix(i, local); !s.ok()) return s;  // sizes and finiteness
    const std::span<const double> translation = records_.of(source.translation);
    const std::span<const double> rotation = records_.of(source.rotation);
    const std::span<const double> scale = records_.of(source.scale);
    node.has_matrix = !source.matrix.empty();
    node.matrix = local;
    if (!node.has_matrix) {
      if (!translation.empty()) node.translation = glm::make_vec3(translation.data());
      if (!rotation.empty()) {
        const glm::dquat r(rotation[3], rotation[0], rotation[1], rotation[2]);
        node.rotation = r / glm::length(r);  // as localMatrix normalizes it
      }
      if (!scale.empty()) node.scale = glm::make_vec3(scale.data());
    }
    node.mesh = source.mesh;
    node.skin = source.skin;
    // Moved: each node's lists are read here for the last time.
    node.instances = std::move(node_instances_[i]);
    node.lights = std::move(node_lights_[i]);
    if (source.mesh >= 0) {
      const size_t targets = morphTargetCount(static_cast<size_t>(source.mesh));
      const tinygltf::Mesh& mesh = model_.meshes[static_cast<size_t>(source.mesh)];
      const std::span<const double> node_weights = records_.of(source.weights);
      const std::span<const double> weights =
          !node_weights.empty() ? node_weights : std::span<const double>(mesh.weights);
      if (!node_weights.empty() && node_weights.size() != targets)
        return fail(path() + ".weights has " + std::to_string(node_weights.size()) +
                    " weights, but " + indexed("meshes", static_cast<size_t>(source.mesh)) +
                    " has " + std::to_string(targets) + " morph targets");
      node.weights.assign(targets, 0.0f);
      if (weights.size() == targets)
        for (size_t k = 0; k < targets; ++k) {
          if (!finiteFloat(weights[k])) return fail(path() + ".weights are not finite");
          node.weights[k] = static_cast<float>(weights[k]);
        }
    }
  }
  for (size_t i = 0; i < n; ++i)
    for (uint32_t child : nodes[i].children) nodes[child].parent = static_cast<int32_t>(i);
  for (size_t k = 0; k < camera_nodes_.size(); ++k)
    nodes[static_cast<size_t>(camera_nodes_[k].first)].camera = static_cast<int32_t>(k);
  scene_.root_nodes.clear();
  for (int root : roots) scene_.root_nodes.push_back(static_cast<uint32_t>(root));

  // World matrices of every tree (joints may lie outside the scene drawn).
  // One tree at a time, roots in node order.
  std::vector<std::pair<size_t, glm::dmat4>> stack;
  for (size_t root = 0; root < n; ++root) {
    if (nodes[root].parent >= 0) continue;
    stack.emplace_back(root, glm::dmat4(1.0));
    while (!stack.empty()) {
      const auto [i, parent_world] = stack.back();
      stack.pop_back();
      nodes[i].world = parent_world * nodes[i].matrix;
      if (!finite(nodes[i].world))
        return fail(indexed("nodes", i) + " has a world transform that overflows");
      for (auto it = nodes[i].children.rbegin(); it != nodes[i].children.rend(); ++it)
        stack.emplace_back(*it, nodes[i].world);
    }
  }
  return {};
}

Status SceneBuilder::convertSkins() {
  scene_.skins.assign(model_.skins.size(), Skin{});
  for (size_t i = 0; i < model_.skins.size(); ++i) {
    const tinygltf::Skin& source = model_.skins[i];
    const std::string path = indexed("skins", i);
    Skin& skin = scene_.skins[i];
    skin.name = source.name;
    skin.skeleton = source.skeleton;
    if (source.joints.empty()) return fail(path + ".joints is empty");
    if (source.joints.size() > 65536)
      return fail(path + ".joints has " + std::to_string(source.joints.size()) +
                  " joints, more than 16-bit joint indices can address");
    for (int joint : source.joints) skin.joints.push_back(static_cast<uint32_t>(joint));
    skin.inverse_bind.assign(source.joints.size(), Mat4(1.0f));
    if (source.inverseBindMatrices >= 0) {
      const std::string ipath = path + ".inverseBindMatrices";
      std::vector<float> values;
      size_t count = 0;
      if (Status s = readAccessor(source.inverseBindMatrices, ipath, AccessorUse::InverseBind,
                                  values, count);
          !s.ok())
        return s;
      if (count < source.joints.size())
        return fail(ipath + " has " + std::to_string(count) + " matrices for " +
                    std::to_string(source.joints.size()) + " joints");
      for (size_t j = 0; j < source.joints.size(); ++j) {
        for (size_t k = 0; k < 16; ++k)
          if (!std::isfinite(values[j * 16 + k]))
            return fail(ipath + " matrix " + std::to_string(j) + " is not finite");
        skin.inverse_bind[j] = glm::make_mat4(values.data() + j * 16);
      }
    }
  }
  // A skinned node's meshes name joints its skin has.
  for (size_t i = 0; i < scene_.nodes.size(); ++i) {
    const Node& node = scene_.nodes[i];
    if (node.skin < 0) continue;
    const size_t joints = scene_.skins[static_cast<size_t>(node.skin)].joints.size();
    for (uint32_t inst : node.instances) {
      const Mesh& mesh = scene_.meshes[scene_.instances[inst].mesh];
      for (const auto* set : {&mesh.joints0, &mesh.joints1})
        for (size_t v = 0; v < set->size(); ++v)
          for (uint16_t j : (*set)[v])
            if (j >= joints)
              return fail(indexed("nodes", i) + " draws " +
                          indexed("meshes", static_cast<size_t>(node.mesh)) + " (" + mesh.name +
                          ") with " + indexed("skins", static_cast<size_t>(node.skin)) +
                          ", but vertex " + std::to_string(v) + " names joint " +
                          std::to_string(j) + " of " + std::to_string(joints));
    }
  }
  return {};
}

}  // namespace tessera::gltf
