// Records from a parsed tinygltf::Model: the generic path, and the reference
// the fast path (scene/gltf_fast_parse.cpp) is tested against.
#include "scene/gltf_records.h"

#include <limits>
#include <stdexcept>

#include "scene/gltf_builder.h"  // finiteFloat

namespace tessera::gltf {
namespace {

template <class T>
PoolRange append(RecordVector<T>& pool, const std::vector<T>& values) {
  if (pool.size() + values.size() > std::numeric_limits<uint32_t>::max())
    throw std::length_error("more numbers than the records address");
  const PoolRange r{static_cast<uint32_t>(pool.size()), static_cast<uint32_t>(values.size())};
  pool.insert(pool.end(), values.begin(), values.end());
  return r;
}

void tripleOf(const tinygltf::Value& phong, const char* key, PhongTriple& out) {
  if (!phong.Has(key)) return;
  const tinygltf::Value& value = phong.Get(key);
  out.state = FieldState::Invalid;
  if (!value.IsArray() || value.ArrayLen() != 3) return;
  for (int k = 0; k < 3; ++k) {
    const tinygltf::Value& e = value.Get(k);
    if (!e.IsNumber() || !finiteFloat(e.GetNumberAsDouble())) return;
    out.value[k] = static_cast<float>(e.GetNumberAsDouble());
  }
  out.state = FieldState::Valid;
}

}  // namespace

// As SceneBuilder's phongObject, readTriple and readNumber judged the Value.
bool lightPhongOf(const tinygltf::Value& extras, LightPhong& out) {
  if (!extras.IsObject() || !extras.Has("phong")) return false;
  const tinygltf::Value& phong = extras.Get("phong");
  if (!phong.IsObject()) {
    out.not_an_object = true;
    return true;
  }
  tripleOf(phong, "ambient", out.ambient);
  tripleOf(phong, "diffuse", out.diffuse);
  tripleOf(phong, "specular", out.specular);
  tripleOf(phong, "attenuation", out.attenuation);
  if (phong.Has("spotExponent")) {
    const tinygltf::Value& e = phong.Get("spotExponent");
    const bool valid = e.IsNumber() && finiteFloat(e.GetNumberAsDouble());
    out.spot_exponent_state = valid ? FieldState::Valid : FieldState::Invalid;
    if (valid) out.spot_exponent = e.GetNumberAsDouble();
  }
  return true;
}

void addNodeRecords(const tinygltf::Model& model, GltfRecords& out) {
  out.nodes.reserve(out.nodes.size() + model.nodes.size());
  for (const tinygltf::Node& node : model.nodes) {
    NodeRecord r;
    r.name = node.name;
    r.mesh = node.mesh;
    r.camera = node.camera;
    r.skin = node.skin;
    r.matrix = append(out.numbers, node.matrix);
    r.translation = append(out.numbers, node.translation);
    r.rotation = append(out.numbers, node.rotation);
    r.scale = append(out.numbers, node.scale);
    r.weights = append(out.numbers, node.weights);
    r.children = append(out.indices, node.children);
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext != node.extensions.end()) {
      const tinygltf::Value& value = ext->second;
      if (value.IsObject() && value.Has("light") && value.Get("light").IsNumber()) {
        r.light_ref = LightRef::Number;
        r.light = value.Get("light").GetNumberAsDouble();
      } else {
        r.light_ref = LightRef::NotANumber;
      }
    }
    out.nodes.push_back(std::move(r));
  }
}

void addLightRecords(const tinygltf::Model& model, GltfRecords& out) {
  out.lights.reserve(out.lights.size() + model.lights.size());
  for (const tinygltf::Light& light : model.lights) {
    LightRecord r;
    r.name = light.name;
    r.type = light.type;
    r.color = append(out.numbers, light.color);
    r.intensity = light.intensity;
    r.range = light.range;
    r.inner_cone = light.spot.innerConeAngle;
    r.outer_cone = light.spot.outerConeAngle;
    LightPhong phong;
    if (lightPhongOf(light.extras, phong)) {
      r.phong = static_cast<int32_t>(out.phongs.size());
      out.phongs.push_back(phong);
    }
    out.lights.push_back(std::move(r));
  }
}

}  // namespace tessera::gltf
