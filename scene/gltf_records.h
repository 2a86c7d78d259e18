// The glTF nodes and KHR_lights_punctual lights as the SceneBuilder reads
// them, compactly: the fields tinygltf::Node and tinygltf::Light carry that
// a Scene is built from, with tinygltf's meaning (defaults, the numbers of a
// partly numeric array up to its first non-number, -1 for an index that is
// absent or not an integer), and number arrays in one shared pool instead of
// a vector each. A file with 262,144 lights holds them in ~60 MB here where
// tinygltf's structures and their extension Value trees took over 1 GB.
//
// Two sources fill them, and give equal records for the same file:
// addNodeRecords and addLightRecords (from a tinygltf::Model, the generic
// path) and
// scene/gltf_fast_parse.h (straight from the JSON text).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "scene/load_memory.h"

namespace tessera::gltf {

// A run of GltfRecords::numbers or GltfRecords::indices.
struct PoolRange {
  uint32_t first = 0;
  uint32_t count = 0;
  bool empty() const { return count == 0; }
};

// What a node's extensions.KHR_lights_punctual.light holds.
enum class LightRef : uint8_t {
  None,        // the node has no KHR_lights_punctual object
  NotANumber,  // it has one whose "light" is absent or not a number
  Number,      // NodeRecord::light holds it
};

struct NodeRecord {
  std::string name;
  int mesh = -1, camera = -1, skin = -1;
  PoolRange matrix, translation, rotation, scale, weights;  // numbers
  PoolRange children;                                       // indices
  LightRef light_ref = LightRef::None;
  double light = 0.0;  // Value::GetNumberAsDouble of "light"
};

// A light's extras.phong (SCENES.md) as SceneBuilder::addLight judges it:
// each field absent, invalid (the load fails naming it) or valid. Judged
// on tinygltf's Value, where nulls are dropped from objects and arrays and
// an object or array left empty is null itself.
enum class FieldState : uint8_t { Absent, Invalid, Valid };

struct PhongTriple {
  FieldState state = FieldState::Absent;
  float value[3] = {0.0f, 0.0f, 0.0f};
};

struct LightPhong {
  bool not_an_object = false;  // extras.phong is there but is not an object
  PhongTriple ambient, diffuse, specular, attenuation;
  FieldState spot_exponent_state = FieldState::Absent;
  double spot_exponent = 0.0;
};

struct LightRecord {
  std::string name;
  std::string type;
  PoolRange color;  // numbers
  double intensity = 1.0;
  double range = 0.0;  // tinygltf's default: 0 is "no range"
  double inner_cone = 0.0;
  double outer_cone = 0.7853981634;  // tinygltf::SpotLight's default
  int32_t phong = -1;                // index into GltfRecords::phongs, -1: no extras.phong
};

// The records' arrays grow with the light count: huge pages (load_memory.h).
template <class T>
using RecordVector = std::vector<T, HugePageAllocator<T>>;

struct GltfRecords {
  RecordVector<NodeRecord> nodes;
  RecordVector<LightRecord> lights;
  RecordVector<double> numbers;
  RecordVector<int> indices;
  RecordVector<LightPhong> phongs;  // of the lights whose extras have a "phong"

  std::span<const double> of(PoolRange r) const { return {numbers.data() + r.first, r.count}; }
  std::span<const int> childrenOf(const NodeRecord& node) const {
    return {indices.data() + node.children.first, node.children.count};
  }
};

// extras.phong of a light's extras Value; false when it has none.
bool lightPhongOf(const tinygltf::Value& extras, LightPhong& out);

// The records of model.nodes and of model.lights, appended to `out`.
void addNodeRecords(const tinygltf::Model& model, GltfRecords& out);
void addLightRecords(const tinygltf::Model& model, GltfRecords& out);

}  // namespace tessera::gltf
