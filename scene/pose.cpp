// Evaluating animations (animation.h): sampling keyframes, recomposing the
// hierarchy's world matrices, and writing the posed, flattened scene:
// instances, cameras and lights placed by their nodes, morphed and skinned
// vertices. Everything is sequential and in a fixed order, so a pose
// depends only on the scene, the time and the selection.
#include "scene/pose.h"

#include <tessera/animation.h>

#include <algorithm>
#include <cctype>

#include <tessera/scene.h>

namespace tessera {
namespace {

Error sceneError(const std::string& what) { return makeError(ErrorKind::Scene, "pose: " + what); }

std::string nodeName(size_t i) { return "nodes[" + std::to_string(i) + "]"; }

bool sameCamera(const Camera& a, const Camera& b) {
  return a.name == b.name && a.projection == b.projection && a.yfov == b.yfov &&
         a.aspect_ratio == b.aspect_ratio && a.xmag == b.xmag && a.ymag == b.ymag &&
         a.znear == b.znear && a.zfar == b.zfar && a.camera_to_world == b.camera_to_world;
}

// The vertex data a frame draws (no morph or skin data: the output is static).
void copyVertexData(const Mesh& from, Mesh& to) {
  to.name = from.name;
  to.positions = from.positions;
  to.normals = from.normals;
  to.texcoords = from.texcoords;
  to.texcoords1 = from.texcoords1;
  to.colors = from.colors;
  to.tangents = from.tangents;
  to.indices = from.indices;
  to.material = from.material;
  to.morph_targets.clear();
  to.morph_weights.clear();
  to.joints0.clear();
  to.joints1.clear();
  to.joint_weights0.clear();
  to.joint_weights1.clear();
}

DQuat slerpShorter(DQuat a, DQuat b, double u) {
  double d = glm::dot(a, b);
  if (d < 0.0) {  // the other hemisphere: -b is the same rotation, nearer
    b = -b;
    d = -d;
  }
  DQuat r;
  if (d > 0.9995) {  // nearly parallel: sin(theta) ~ 0; normalized lerp is exact enough
    r = a * (1.0 - u) + b * u;
  } else {
    const double theta = std::acos(d);
    const double s = std::sin(theta);
    r = a * (std::sin((1.0 - u) * theta) / s) + b * (std::sin(u * theta) / s);
  }
  return glm::normalize(r);
}

}  // namespace

DMat4 Node::localMatrix() const {
  if (has_matrix) return matrix;
  DMat4 m = glm::mat4_cast(rotation);
  m[0] *= scale.x;
  m[1] *= scale.y;
  m[2] *= scale.z;
  m[3] = glm::dvec4(translation, 1.0);
  return m;  // T * R * S, as the loader composes it
}

Expected<AnimationSelection> parseAnimationSelection(const std::string& text) {
  if (text.empty()) return makeError(ErrorKind::Usage, "--animation needs a name, an index or all");
  if (text == "all") return AnimationSelection::all();
  if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
    if (text.size() > 9) return makeError(ErrorKind::Usage, "animation index " + text + " is too large");
    return AnimationSelection::byIndex(static_cast<uint32_t>(std::stoul(text)));
  }
  return AnimationSelection::byName(text);
}

Expected<std::vector<uint32_t>> selectAnimations(const Scene& scene,
                                                 const AnimationSelection& which) {
  std::vector<uint32_t> chosen;
  const size_t n = scene.animations.size();
  switch (which.kind) {
    case AnimationSelection::Kind::All:
      for (size_t i = 0; i < n; ++i) chosen.push_back(static_cast<uint32_t>(i));
      return chosen;
    case AnimationSelection::Kind::Index:
      if (which.index < n) return std::vector<uint32_t>{which.index};
      break;
    case AnimationSelection::Kind::Name:
      for (size_t i = 0; i < n; ++i)
        if (scene.animations[i].name == which.name) return std::vector<uint32_t>{static_cast<uint32_t>(i)};
      break;
  }
  std::string known;
  for (size_t i = 0; i < n; ++i) {
    if (!known.empty()) known += ", ";
    known += std::to_string(i) + " \"" + scene.animations[i].name + "\"";
  }
  const std::string asked = which.kind == AnimationSelection::Kind::Index
                                ? std::to_string(which.index)
                                : "named \"" + which.name + "\"";
  return makeError(ErrorKind::Usage, "no animation " + asked + " in the scene (" +
                                         (known.empty() ? std::string("it has no animations")
                                                        : "it has " + known) +
                                         "; \"all\" plays every one)");
}

Expected<std::optional<TimeRange>> animationTimeRange(const Scene& scene,
                                                      const AnimationSelection& which) {
  Expected<std::vector<uint32_t>> chosen = selectAnimations(scene, which);
  if (!chosen) return chosen.error();
  std::optional<TimeRange> range;
  for (uint32_t a : *chosen)
    for (const AnimationChannel& ch : scene.animations[a].channels) {
      if (ch.sampler >= scene.animations[a].samplers.size()) continue;
      const std::vector<float>& input = scene.animations[a].samplers[ch.sampler].input;
      if (input.empty()) continue;
      const TimeRange r{input.front(), input.back()};
      if (!range) range = r;
      range->start = std::min(range->start, r.start);
      range->end = std::max(range->end, r.end);
    }
  return range;
}

bool sceneIsAnimated(const Scene& scene) { return !scene.animations.empty(); }

bool sampleAnimation(const AnimationSampler& sampler, double time, bool rotation,
                     std::vector<double>& out) {
  const size_t n = sampler.input.size();
  const size_t c = sampler.components;
  const bool cubic = sampler.interpolation == Interpolation::CubicSpline;
  const size_t per_key = cubic ? 3 : 1;
  if (n == 0 || c == 0 || (rotation && c != 4) || sampler.output.size() != n * c * per_key)
    return false;
  out.resize(c);
  const float* values = sampler.output.data();
  auto value = [&](size_t k) { return values + (k * per_key + (cubic ? 1 : 0)) * c; };
  auto hold = [&](size_t k) {
    for (size_t i = 0; i < c; ++i) out[i] = value(k)[i];
    return true;
  };
  if (!(time > sampler.input.front())) return hold(0);  // before (or at) the first key
  if (time >= sampler.input.back()) return hold(n - 1);  // at or after the last
  // input[k] <= time < input[k + 1], and the interval is > 0.
  const size_t k = static_cast<size_t>(
      std::upper_bound(sampler.input.begin(), sampler.input.end(), time,
                       [](double t, float key) { return t < static_cast<double>(key); }) -
      sampler.input.begin() - 1);
  const double t0 = sampler.input[k], t1 = sampler.input[k + 1];
  const double dt = t1 - t0;
  const double u = (time - t0) / dt;
  const float* v0 = value(k);
  const float* v1 = value(k + 1);
  switch (sampler.interpolation) {
    case Interpolation::Step: return hold(k);
    case Interpolation::Linear:
      if (rotation) {
        const DQuat q = slerpShorter(DQuat(v0[3], v0[0], v0[1], v0[2]),
                                     DQuat(v1[3], v1[0], v1[1], v1[2]), u);
        out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
      } else {
        for (size_t i = 0; i < c; ++i) out[i] = (1.0 - u) * v0[i] + u * v1[i];
      }
      return true;
    case Interpolation::CubicSpline: {
      // glTF 2.0 Appendix C: tangents b_k (out of key k) and a_{k+1} (into
      // key k+1), per second, scaled by the interval dt.
      const float* b0 = values + (k * 3 + 2) * c;
      const float* a1 = values + ((k + 1) * 3) * c;
      const double u2 = u * u, u3 = u2 * u;
      const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u;
      const double h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
      for (size_t i = 0; i < c; ++i)
        out[i] = h00 * v0[i] + h10 * dt * b0[i] + h01 * v1[i] + h11 * dt * a1[i];
      if (rotation) {
        const double len =
            std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
        if (!(len > 0.0)) return hold(k);
        for (size_t i = 0; i < 4; ++i) out[i] /= len;
      }
      return true;
    }
  }
  return false;
}

Camera posedCamera(const Scene& scene, const Scene& posed, const Camera& camera) {
  for (size_t k = 0; k < scene.cameras.size() && k < posed.cameras.size(); ++k)
    if (sameCamera(camera, scene.cameras[k])) return posed.cameras[k];
  return camera;
}

Status poseScene(const Scene& scene, double time_seconds, const AnimationSelection& which,
                 Scene& out) {
  if (&out == &scene) return makeError(ErrorKind::Usage, "poseScene: out must not be the scene");
  if (!std::isfinite(time_seconds))
    return makeError(ErrorKind::Usage, "animation time " + std::to_string(time_seconds) +
                                           " is not finite");
  Expected<std::vector<uint32_t>> chosen = selectAnimations(scene, which);
  if (!chosen) return chosen.error();

  // The static parts, copied into out's buffers.
  out.name = scene.name;
  out.instances = scene.instances;
  out.materials = scene.materials;
  out.lights = scene.lights;
  out.ambient = scene.ambient;
  out.camera = scene.camera;
  out.cameras = scene.cameras;
  out.camera_indices = scene.camera_indices;
  out.textures = scene.textures;
  out.nodes = scene.nodes;
  out.root_nodes = scene.root_nodes;
  out.animations.clear();
  out.skins.clear();
  const size_t node_count = scene.nodes.size();
  for (size_t i = 0; i < node_count; ++i) {
    const Node& node = scene.nodes[i];
    if (node.parent >= 0 && static_cast<size_t>(node.parent) >= node_count)
      return sceneError(nodeName(i) + ".parent is out of range");
    for (uint32_t child : node.children)
      if (child >= node_count || scene.nodes[child].parent != static_cast<int32_t>(i))
        return sceneError(nodeName(i) + " has child " + std::to_string(child) +
                          " whose parent is not " + nodeName(i));
    out.nodes[i].skin = -1;  // the output has no skins
  }

  // Sample every selected channel into the nodes' local transforms.
  std::vector<double> value;
  for (uint32_t a : *chosen) {
    const Animation& anim = scene.animations[a];
    const std::string apath = "animations[" + std::to_string(a) + "]";
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const AnimationChannel& ch = anim.channels[c];
      const std::string cpath = apath + ".channels[" + std::to_string(c) + "]";
      if (ch.node >= node_count || ch.sampler >= anim.samplers.size())
        return sceneError(cpath + " refers to a node or sampler out of range");
      Node& node = out.nodes[ch.node];
      const bool rotation = ch.path == AnimationPath::Rotation;
      const AnimationSampler& sampler = anim.samplers[ch.sampler];
      const size_t expected = ch.path == AnimationPath::Weights ? node.weights.size()
                              : rotation                        ? 4
                                                                : 3;
      if (sampler.components != expected || !sampleAnimation(sampler, time_seconds, rotation, value))
        return sceneError(cpath + "'s sampler is malformed or does not fit " + nodeName(ch.node));
      if (node.has_matrix && ch.path != AnimationPath::Weights)
        return sceneError(cpath + " animates " + nodeName(ch.node) + ", which has a matrix");
      switch (ch.path) {
        case AnimationPath::Translation: node.translation = DVec3(value[0], value[1], value[2]); break;
        case AnimationPath::Scale: node.scale = DVec3(value[0], value[1], value[2]); break;
        case AnimationPath::Rotation: node.rotation = DQuat(value[3], value[0], value[1], value[2]); break;
        case AnimationPath::Weights:
          for (size_t k = 0; k < value.size(); ++k) node.weights[k] = static_cast<float>(value[k]);
          break;
      }
    }
  }

  // World matrices, parents before children, every tree.
  std::vector<char> reached(node_count, 0);
  std::vector<std::pair<size_t, DMat4>> stack;
  for (size_t i = node_count; i-- > 0;)
    if (out.nodes[i].parent < 0) stack.emplace_back(i, DMat4(1.0));
  while (!stack.empty()) {
    const auto [i, parent_world] = stack.back();
    stack.pop_back();
    if (reached[i]) return sceneError(nodeName(i) + " is reached twice (a cycle)");
    reached[i] = 1;
    Node& node = out.nodes[i];
    node.world = parent_world * node.localMatrix();
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.emplace_back(*it, node.world);
  }

  // Instances, cameras and lights follow their nodes.
  std::vector<int32_t> instance_node(out.instances.size(), -1);
  std::vector<int32_t> camera_node(out.cameras.size(), -1);
  for (size_t i = 0; i < node_count; ++i) {
    const Node& node = out.nodes[i];
    if (!reached[i]) continue;
    const Mat4 world(node.world);
    for (uint32_t inst : node.instances) {
      if (inst >= out.instances.size() || instance_node[inst] >= 0)
        return sceneError(nodeName(i) + " places instance " + std::to_string(inst) +
                          ", which is out of range or placed twice");
      instance_node[inst] = static_cast<int32_t>(i);
      out.instances[inst].object_to_world = world;
    }
    if (node.camera >= 0) {
      if (static_cast<size_t>(node.camera) >= out.cameras.size())
        return sceneError(nodeName(i) + ".camera is out of range");
      camera_node[static_cast<size_t>(node.camera)] = static_cast<int32_t>(i);
      out.cameras[static_cast<size_t>(node.camera)].camera_to_world = world;
    }
    for (uint32_t l : node.lights) {
      if (l >= out.lights.size()) return sceneError(nodeName(i) + " places a light out of range");
      Light& light = out.lights[l];
      light.position = Vec3(node.world[3]);
      const DVec3 axis(node.world * glm::dvec4(0.0, 0.0, -1.0, 0.0));  // lights point down -Z
      const double length = glm::length(axis);
      if (length > 0.0 && std::isfinite(length)) light.direction = Vec3(axis / length);
    }
  }
  if (scene.camera) out.camera = posedCamera(scene, out, *scene.camera);

  // Meshes: morphed and skinned instances get posed vertices, in place when
  // the instance is the mesh's only user, else in a mesh of their own.
  const size_t mesh_count = scene.meshes.size();
  std::vector<uint32_t> users(mesh_count, 0);
  for (const MeshInstance& inst : scene.instances) {
    if (inst.mesh >= mesh_count) return sceneError("an instance's mesh is out of range");
    ++users[inst.mesh];
  }
  auto needsPose = [&](size_t inst) {
    const int32_t n = instance_node[inst];
    if (n < 0) return false;
    const Mesh& mesh = scene.meshes[scene.instances[inst].mesh];
    return !mesh.morph_targets.empty() || (scene.nodes[static_cast<size_t>(n)].skin >= 0 && !mesh.joints0.empty());
  };
  size_t extra = 0;
  for (size_t i = 0; i < scene.instances.size(); ++i)
    if (needsPose(i) && users[scene.instances[i].mesh] > 1) ++extra;
  out.meshes.resize(mesh_count + extra);
  for (size_t m = 0; m < mesh_count; ++m) copyVertexData(scene.meshes[m], out.meshes[m]);

  std::vector<Mat4> joint_matrices;
  size_t next_extra = mesh_count;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    if (!needsPose(i)) continue;
    const uint32_t m = scene.instances[i].mesh;
    const Mesh& src = scene.meshes[m];
    const size_t ni = static_cast<size_t>(instance_node[i]);
    const Node& node = out.nodes[ni];
    const std::string where = nodeName(ni) + "'s mesh \"" + src.name + "\"";
    Mesh* dst = &out.meshes[m];
    if (users[m] > 1) {
      dst = &out.meshes[next_extra];
      copyVertexData(src, *dst);
      out.instances[i].mesh = static_cast<uint32_t>(next_extra++);
    }
    const size_t nv = src.positions.size();
    if (src.normals.size() != nv) return sceneError(where + " has normals not one per position");

    // Morph targets: p + sum w_t dp_t, n + sum w_t dn_t.
    bool normals_moved = false;
    for (size_t t = 0; t < src.morph_targets.size(); ++t) {
      const MorphTarget& target = src.morph_targets[t];
      const float w = t < node.weights.size() ? node.weights[t] : 0.0f;
      if ((!target.positions.empty() && target.positions.size() != nv) ||
          (!target.normals.empty() && target.normals.size() != nv))
        return sceneError(where + " morph target " + std::to_string(t) +
                          " does not have one delta per vertex");
      if (w == 0.0f) continue;
      for (size_t v = 0; v < target.positions.size(); ++v) dst->positions[v] += w * target.positions[v];
      for (size_t v = 0; v < target.normals.size(); ++v) dst->normals[v] += w * target.normals[v];
      normals_moved = normals_moved || !target.normals.empty();
    }
    if (normals_moved)
      for (Vec3& n : dst->normals) {
        const float len = glm::length(n);
        if (len > 0.0f) n /= len;
      }

    // Linear blend skinning: sum of w_k * world(joint_k) * inverseBind_k.
    const int32_t skin_index = scene.nodes[ni].skin;
    if (skin_index < 0 || src.joints0.empty()) continue;
    if (static_cast<size_t>(skin_index) >= scene.skins.size())
      return sceneError(nodeName(ni) + ".skin is out of range");
    const Skin& skin = scene.skins[static_cast<size_t>(skin_index)];
    if (skin.inverse_bind.size() != skin.joints.size())
      return sceneError("skins[" + std::to_string(skin_index) + "] has " +
                        std::to_string(skin.inverse_bind.size()) + " inverse bind matrices for " +
                        std::to_string(skin.joints.size()) + " joints");
    joint_matrices.resize(skin.joints.size());
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      if (skin.joints[j] >= node_count || !reached[skin.joints[j]])
        return sceneError("skins[" + std::to_string(skin_index) + "] joint " + std::to_string(j) +
                          " is not a node of the hierarchy");
      joint_matrices[j] = Mat4(out.nodes[skin.joints[j]].world * DMat4(skin.inverse_bind[j]));
    }
    const bool eight = !src.joints1.empty();
    if (src.joints0.size() != nv || src.joint_weights0.size() != nv ||
        (eight && (src.joints1.size() != nv || src.joint_weights1.size() != nv)))
      return sceneError(where + " does not have joints and weights for every vertex");
    const bool has_tangents = dst->tangents.size() == nv;
    for (size_t v = 0; v < nv; ++v) {
      Mat4 blend(0.0f);
      float total = 0.0f;
      for (int set = 0; set < (eight ? 2 : 1); ++set) {
        const std::array<uint16_t, 4>& js = set == 0 ? src.joints0[v] : src.joints1[v];
        const Vec4& ws = set == 0 ? src.joint_weights0[v] : src.joint_weights1[v];
        for (int k = 0; k < 4; ++k) {
          if (ws[k] == 0.0f) continue;
          if (js[static_cast<size_t>(k)] >= joint_matrices.size())
            return sceneError(where + " vertex " + std::to_string(v) + " names joint " +
                              std::to_string(js[static_cast<size_t>(k)]) + " of " +
                              std::to_string(joint_matrices.size()));
          blend += ws[k] * joint_matrices[js[static_cast<size_t>(k)]];
          total += ws[k];
        }
      }
      if (!(total > 0.0f)) blend = Mat4(1.0f);  // no influence: stays where it is
      dst->positions[v] = Vec3(blend * Vec4(dst->positions[v], 1.0f));
      const Mat3 linear(blend);
      const float det = glm::determinant(linear);
      const Mat3 normal_matrix = det != 0.0f ? glm::transpose(glm::inverse(linear)) : linear;
      const Vec3 n = normal_matrix * dst->normals[v];
      const float nl = glm::length(n);
      if (nl > 0.0f && std::isfinite(nl)) dst->normals[v] = n / nl;
      if (has_tangents) {
        const Vec3 t = linear * Vec3(dst->tangents[v]);
        const float tl = glm::length(t);
        if (tl > 0.0f && std::isfinite(tl)) dst->tangents[v] = Vec4(t / tl, dst->tangents[v].w);
      }
    }
    // Skinned vertices are placed by the joints; the node's transform is ignored.
    out.instances[i].object_to_world = Mat4(1.0f);
  }
  return {};
}

}  // namespace tessera
