// Two Scenes compared field by field, numbers by their bits (so -0 and +0,
// or two NaNs of different payloads, differ): what "the same Scene" means
// for the loader's two ways of reading nodes and lights
// (tests/test_gltf_fast_path.cpp). sceneDifference names the first field
// that differs, "" when none does.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include <tessera/scene.h>

namespace tessera::testing {

class SceneDiff {
 public:
  std::string first;  // the first difference found, "" for none

  bool ok() const { return first.empty(); }

  void check(bool same, const std::string& what) {
    if (!same && first.empty()) first = what;
  }
  // Plain values (numbers, glm vectors and matrices, enums): their bytes.
  template <class T>
  void bits(const T& a, const T& b, const std::string& what) {
    static_assert(std::is_trivially_copyable_v<T>);
    check(std::memcmp(&a, &b, sizeof(T)) == 0, what);
  }
  template <class T>
  void array(const std::vector<T>& a, const std::vector<T>& b, const std::string& what) {
    check(a.size() == b.size(), what + " count");
    if (!ok() || a.empty()) return;
    check(std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0, what);
  }
  void text(const std::string& a, const std::string& b, const std::string& what) {
    check(a == b, what + " (\"" + a + "\" vs \"" + b + "\")");
  }

  void light(const Light& a, const Light& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    bits(a.type, b.type, w + ".type");
    bits(a.ambient, b.ambient, w + ".ambient");
    bits(a.diffuse, b.diffuse, w + ".diffuse");
    bits(a.specular, b.specular, w + ".specular");
    bits(a.position, b.position, w + ".position");
    bits(a.direction, b.direction, w + ".direction");
    bits(a.attenuation, b.attenuation, w + ".attenuation");
    bits(a.range, b.range, w + ".range");
    bits(a.inner_cone, b.inner_cone, w + ".inner_cone");
    bits(a.outer_cone, b.outer_cone, w + ".outer_cone");
    bits(a.spot_exponent, b.spot_exponent, w + ".spot_exponent");
  }

  void node(const Node& a, const Node& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    bits(a.parent, b.parent, w + ".parent");
    array(a.children, b.children, w + ".children");
    bits(a.has_matrix, b.has_matrix, w + ".has_matrix");
    bits(a.matrix, b.matrix, w + ".matrix");
    bits(a.translation, b.translation, w + ".translation");
    bits(a.rotation, b.rotation, w + ".rotation");
    bits(a.scale, b.scale, w + ".scale");
    bits(a.world, b.world, w + ".world");
    bits(a.mesh, b.mesh, w + ".mesh");
    array(a.instances, b.instances, w + ".instances");
    bits(a.camera, b.camera, w + ".camera");
    array(a.lights, b.lights, w + ".lights");
    bits(a.skin, b.skin, w + ".skin");
    array(a.weights, b.weights, w + ".weights");
  }

  void camera(const Camera& a, const Camera& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    bits(a.projection, b.projection, w + ".projection");
    bits(a.yfov, b.yfov, w + ".yfov");
    check(a.aspect_ratio.has_value() == b.aspect_ratio.has_value(), w + ".aspect_ratio");
    if (a.aspect_ratio && b.aspect_ratio)
      bits(*a.aspect_ratio, *b.aspect_ratio, w + ".aspect_ratio");
    bits(a.xmag, b.xmag, w + ".xmag");
    bits(a.ymag, b.ymag, w + ".ymag");
    bits(a.znear, b.znear, w + ".znear");
    bits(a.zfar, b.zfar, w + ".zfar");
    bits(a.camera_to_world, b.camera_to_world, w + ".camera_to_world");
  }

  void textureRef(const TextureRef& a, const TextureRef& b, const std::string& w) {
    bits(a.texture, b.texture, w + ".texture");
    bits(a.texcoord, b.texcoord, w + ".texcoord");
    bits(a.sampler.wrap_s, b.sampler.wrap_s, w + ".sampler.wrap_s");
    bits(a.sampler.wrap_t, b.sampler.wrap_t, w + ".sampler.wrap_t");
    bits(a.sampler.mag, b.sampler.mag, w + ".sampler.mag");
    bits(a.sampler.min, b.sampler.min, w + ".sampler.min");
    bits(a.sampler.mipmaps, b.sampler.mipmaps, w + ".sampler.mipmaps");
    bits(a.sampler.mip, b.sampler.mip, w + ".sampler.mip");
    bits(a.transform.offset, b.transform.offset, w + ".transform.offset");
    bits(a.transform.rotation, b.transform.rotation, w + ".transform.rotation");
    bits(a.transform.scale, b.transform.scale, w + ".transform.scale");
  }

  void material(const Material& a, const Material& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    bits(a.ambient, b.ambient, w + ".ambient");
    bits(a.diffuse, b.diffuse, w + ".diffuse");
    bits(a.specular, b.specular, w + ".specular");
    bits(a.emission, b.emission, w + ".emission");
    bits(a.shininess, b.shininess, w + ".shininess");
    bits(a.double_sided, b.double_sided, w + ".double_sided");
    bits(a.alpha_mode, b.alpha_mode, w + ".alpha_mode");
    bits(a.alpha_cutoff, b.alpha_cutoff, w + ".alpha_cutoff");
    bits(a.base_color, b.base_color, w + ".base_color");
    bits(a.metallic, b.metallic, w + ".metallic");
    bits(a.roughness, b.roughness, w + ".roughness");
    bits(a.phong_fixed, b.phong_fixed, w + ".phong_fixed");
    textureRef(a.base_color_texture, b.base_color_texture, w + ".base_color_texture");
    textureRef(a.metallic_roughness_texture, b.metallic_roughness_texture,
               w + ".metallic_roughness_texture");
    textureRef(a.emissive_texture, b.emissive_texture, w + ".emissive_texture");
    textureRef(a.normal_texture, b.normal_texture, w + ".normal_texture");
    bits(a.normal_scale, b.normal_scale, w + ".normal_scale");
  }

  void mesh(const Mesh& a, const Mesh& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    array(a.positions, b.positions, w + ".positions");
    array(a.normals, b.normals, w + ".normals");
    array(a.texcoords, b.texcoords, w + ".texcoords");
    array(a.texcoords1, b.texcoords1, w + ".texcoords1");
    array(a.colors, b.colors, w + ".colors");
    array(a.tangents, b.tangents, w + ".tangents");
    array(a.indices, b.indices, w + ".indices");
    bits(a.material, b.material, w + ".material");
    check(a.morph_targets.size() == b.morph_targets.size(), w + ".morph_targets count");
    for (size_t i = 0; ok() && i < a.morph_targets.size(); ++i) {
      array(a.morph_targets[i].positions, b.morph_targets[i].positions,
            w + ".morph_targets[" + std::to_string(i) + "].positions");
      array(a.morph_targets[i].normals, b.morph_targets[i].normals,
            w + ".morph_targets[" + std::to_string(i) + "].normals");
    }
    array(a.morph_weights, b.morph_weights, w + ".morph_weights");
    array(a.joints0, b.joints0, w + ".joints0");
    array(a.joints1, b.joints1, w + ".joints1");
    array(a.joint_weights0, b.joint_weights0, w + ".joint_weights0");
    array(a.joint_weights1, b.joint_weights1, w + ".joint_weights1");
  }

  void texture(const Texture& a, const Texture& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    bits(a.color_space, b.color_space, w + ".color_space");
    check(a.levels.size() == b.levels.size(), w + ".levels count");
    for (size_t i = 0; ok() && i < a.levels.size(); ++i) {
      const std::string l = w + ".levels[" + std::to_string(i) + "]";
      bits(a.levels[i].width, b.levels[i].width, l + ".width");
      bits(a.levels[i].height, b.levels[i].height, l + ".height");
      bits(a.levels[i].offset, b.levels[i].offset, l + ".offset");
    }
    array(a.texels, b.texels, w + ".texels");
  }

  void animation(const Animation& a, const Animation& b, const std::string& w) {
    text(a.name, b.name, w + ".name");
    check(a.samplers.size() == b.samplers.size(), w + ".samplers count");
    for (size_t i = 0; ok() && i < a.samplers.size(); ++i) {
      const std::string s = w + ".samplers[" + std::to_string(i) + "]";
      array(a.samplers[i].input, b.samplers[i].input, s + ".input");
      array(a.samplers[i].output, b.samplers[i].output, s + ".output");
      bits(a.samplers[i].components, b.samplers[i].components, s + ".components");
      bits(a.samplers[i].interpolation, b.samplers[i].interpolation, s + ".interpolation");
    }
    check(a.channels.size() == b.channels.size(), w + ".channels count");
    for (size_t i = 0; ok() && i < a.channels.size(); ++i) {
      const std::string c = w + ".channels[" + std::to_string(i) + "]";
      bits(a.channels[i].sampler, b.channels[i].sampler, c + ".sampler");
      bits(a.channels[i].node, b.channels[i].node, c + ".node");
      bits(a.channels[i].path, b.channels[i].path, c + ".path");
    }
  }

  template <class T, class F>
  void each(const std::vector<T>& a, const std::vector<T>& b, const std::string& what, F&& f) {
    check(a.size() == b.size(),
          what + " count (" + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + ")");
    for (size_t i = 0; ok() && i < a.size(); ++i)
      f(a[i], b[i], what + "[" + std::to_string(i) + "]");
  }

  void scene(const Scene& a, const Scene& b) {
    text(a.name, b.name, "name");
    bits(a.ambient, b.ambient, "ambient");
    each(a.lights, b.lights, "lights",
         [&](const Light& x, const Light& y, const std::string& w) { light(x, y, w); });
    each(a.nodes, b.nodes, "nodes",
         [&](const Node& x, const Node& y, const std::string& w) { node(x, y, w); });
    array(a.root_nodes, b.root_nodes, "root_nodes");
    each(a.instances, b.instances, "instances",
         [&](const MeshInstance& x, const MeshInstance& y, const std::string& w) {
           bits(x.mesh, y.mesh, w + ".mesh");
           bits(x.object_to_world, y.object_to_world, w + ".object_to_world");
         });
    check(a.camera.has_value() == b.camera.has_value(), "camera");
    if (a.camera && b.camera) camera(*a.camera, *b.camera, "camera");
    each(a.cameras, b.cameras, "cameras",
         [&](const Camera& x, const Camera& y, const std::string& w) { camera(x, y, w); });
    array(a.camera_indices, b.camera_indices, "camera_indices");
    each(a.meshes, b.meshes, "meshes",
         [&](const Mesh& x, const Mesh& y, const std::string& w) { mesh(x, y, w); });
    each(a.materials, b.materials, "materials",
         [&](const Material& x, const Material& y, const std::string& w) { material(x, y, w); });
    check(a.textures.size() == b.textures.size(), "textures count");
    for (size_t i = 0; ok() && i < a.textures.size(); ++i) {
      check(static_cast<bool>(a.textures[i]) == static_cast<bool>(b.textures[i]),
            "textures[" + std::to_string(i) + "]");
      if (a.textures[i] && b.textures[i])
        texture(*a.textures[i], *b.textures[i], "textures[" + std::to_string(i) + "]");
    }
    each(a.animations, b.animations, "animations",
         [&](const Animation& x, const Animation& y, const std::string& w) { animation(x, y, w); });
    each(a.skins, b.skins, "skins", [&](const Skin& x, const Skin& y, const std::string& w) {
      text(x.name, y.name, w + ".name");
      array(x.joints, y.joints, w + ".joints");
      array(x.inverse_bind, y.inverse_bind, w + ".inverse_bind");
      bits(x.skeleton, y.skeleton, w + ".skeleton");
    });
  }
};

// "" when a and b are the same Scene, else the first field that differs.
inline std::string sceneDifference(const Scene& a, const Scene& b) {
  SceneDiff diff;
  diff.scene(a, b);
  return diff.first;
}

}  // namespace tessera::testing
