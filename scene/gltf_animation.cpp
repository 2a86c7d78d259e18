// glTF animations (glTF 2.0 3.11) into Scene::animations: samplers (key
// times, values, interpolation) and channels (target node and path), every
// index, type and count checked. KHR_animation_pointer is refused by name.
#include "scene/gltf_builder.h"

#include <algorithm>

namespace tessera::gltf {

constexpr const char* kAnimationPointer = "KHR_animation_pointer";

// KHR_animation_pointer channels have no target.node, which tinygltf 2.7
// requires: it drops them, so the file would play without them. Refused
// instead, wherever the file shows the extension.
Status SceneBuilder::checkAnimationExtensions() const {
  const std::string why = std::string(" uses the extension ") + kAnimationPointer +
                          ", which is not supported (its channel targets cannot be read)";
  for (size_t i = 0; i < model_.extensionsRequired.size(); ++i)
    if (model_.extensionsRequired[i] == kAnimationPointer)
      return fail(indexed("extensionsRequired", i) + why);
  for (size_t i = 0; i < model_.extensionsUsed.size(); ++i)
    if (model_.extensionsUsed[i] == kAnimationPointer)
      return fail(indexed("extensionsUsed", i) + why);
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    const tinygltf::Animation& anim = model_.animations[a];
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = anim.channels[c];
      const std::string path = indexed("animations", a) + indexed(".channels", c);
      if (ch.target_extensions.count(kAnimationPointer) != 0 || ch.target_path == "pointer")
        return fail(path + ".target" + why);
    }
  }
  return {};
}

namespace {

bool parsePath(const std::string& text, AnimationPath& out) {
  if (text == "translation") out = AnimationPath::Translation;
  else if (text == "rotation") out = AnimationPath::Rotation;
  else if (text == "scale") out = AnimationPath::Scale;
  else if (text == "weights") out = AnimationPath::Weights;
  else return false;
  return true;
}

}  // namespace

Status SceneBuilder::convertAnimations() {
  scene_.animations.assign(model_.animations.size(), Animation{});
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    const tinygltf::Animation& source = model_.animations[a];
    const std::string apath = indexed("animations", a);
    Animation& anim = scene_.animations[a];
    anim.name = source.name;
    // The path each sampler serves decides its output's type; a sampler
    // shared by channels of different paths (or weight counts) is refused.
    std::vector<int> sampler_path(source.samplers.size(), -1);
    std::vector<size_t> sampler_components(source.samplers.size(), 0);
    for (size_t c = 0; c < source.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = source.channels[c];
      const std::string cpath = apath + indexed(".channels", c);
      if (ch.target_node < 0) continue;  // glTF 2.0 3.11.1: no target node, ignored
      AnimationChannel channel;
      if (!parsePath(ch.target_path, channel.path))
        return fail(cpath + ".target.path \"" + ch.target_path +
                    "\" is not translation, rotation, scale or weights");
      // Indices checked by checkIndices.
      channel.node = static_cast<uint32_t>(ch.target_node);
      channel.sampler = static_cast<uint32_t>(ch.sampler);
      const NodeRecord& node = records_.nodes[channel.node];
      size_t components = channel.path == AnimationPath::Rotation ? 4 : 3;
      if (channel.path == AnimationPath::Weights) {
        components = node.mesh >= 0 ? morphTargetCount(static_cast<size_t>(node.mesh)) : 0;
        if (components == 0)
          return fail(cpath + " animates the weights of " + indexed("nodes", channel.node) +
                      ", which has no mesh with morph targets");
      } else if (!node.matrix.empty()) {
        return fail(cpath + " animates " + indexed("nodes", channel.node) +
                    ", which has a matrix (animated nodes must use translation, rotation, "
                    "scale)");
      }
      const int path_id = static_cast<int>(channel.path);
      int& used = sampler_path[channel.sampler];
      if (used >= 0 && (used != path_id || sampler_components[channel.sampler] != components))
        return fail(cpath + ".sampler " + std::to_string(channel.sampler) +
                    " also serves a channel of another path or weight count");
      used = path_id;
      sampler_components[channel.sampler] = components;
      anim.channels.push_back(channel);
    }

    anim.samplers.assign(source.samplers.size(), AnimationSampler{});
    for (size_t k = 0; k < source.samplers.size(); ++k) {
      const tinygltf::AnimationSampler& sampler = source.samplers[k];
      const std::string spath = apath + indexed(".samplers", k);
      AnimationSampler& out = anim.samplers[k];
      if (sampler.interpolation.empty() || sampler.interpolation == "LINEAR")
        out.interpolation = Interpolation::Linear;
      else if (sampler.interpolation == "STEP")
        out.interpolation = Interpolation::Step;
      else if (sampler.interpolation == "CUBICSPLINE")
        out.interpolation = Interpolation::CubicSpline;
      else
        return fail(spath + ".interpolation \"" + sampler.interpolation +
                    "\" is not LINEAR, STEP or CUBICSPLINE");
      if (sampler_path[k] < 0) continue;  // no channel uses it: not read
      const auto path = static_cast<AnimationPath>(sampler_path[k]);

      size_t keys = 0;
      if (Status s = readAccessor(sampler.input, spath + ".input", AccessorUse::KeyTimes,
                                  out.input, keys);
          !s.ok())
        return s;
      if (keys == 0) return fail(spath + ".input has no keys");
      for (size_t i = 0; i < keys; ++i) {
        if (!std::isfinite(out.input[i]))
          return fail(spath + ".input key " + std::to_string(i) + " is not finite");
        if (i > 0 && out.input[i] < out.input[i - 1])
          return fail(spath + ".input key " + std::to_string(i) + " (" +
                      std::to_string(out.input[i]) + " s) is before the key before it");
      }

      const AccessorUse use = path == AnimationPath::Rotation  ? AccessorUse::KeyRotation
                              : path == AnimationPath::Weights ? AccessorUse::KeyWeights
                                                               : AccessorUse::Vec3Float;
      size_t elements = 0;
      if (Status s = readAccessor(sampler.output, spath + ".output", use, out.output, elements);
          !s.ok())
        return s;
      out.components = static_cast<uint32_t>(sampler_components[k]);
      const size_t per_key = out.interpolation == Interpolation::CubicSpline ? 3 : 1;
      const size_t values_per_element = static_cast<size_t>(componentCount(use));
      const size_t expected = keys * per_key * out.components;
      if (elements * values_per_element != expected)
        return fail(spath + ".output has " + std::to_string(elements) + " elements; " +
                    std::to_string(keys) + " keys of " + sampler.interpolation +
                    (sampler.interpolation.empty() ? "LINEAR" : "") + " " +
                    (path == AnimationPath::Weights
                         ? std::to_string(out.components) + " weights"
                         : std::string(path == AnimationPath::Rotation ? "rotations"
                                                                       : "vectors")) +
                    " need " + std::to_string(expected / values_per_element));
      for (size_t i = 0; i < out.output.size(); ++i)
        if (!std::isfinite(out.output[i]))
          return fail(spath + ".output value " + std::to_string(i) + " is not finite");
      if (path == AnimationPath::Rotation) {
        // Unit quaternions at the keys (the values, not the tangents).
        for (size_t key = 0; key < keys; ++key) {
          float* q = out.output.data() + (key * per_key + (per_key == 3 ? 1 : 0)) * 4;
          const double length =
              std::sqrt(double{q[0]} * q[0] + double{q[1]} * q[1] + double{q[2]} * q[2] +
                        double{q[3]} * q[3]);
          if (!(length > 0.0))
            return fail(spath + ".output key " + std::to_string(key) +
                        " is not a rotation quaternion");
          for (int c = 0; c < 4; ++c) q[c] = static_cast<float>(q[c] / length);
        }
      }
    }
  }
  return {};
}

}  // namespace tessera::gltf
