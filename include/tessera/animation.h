// Animation: the node hierarchy a scene was flattened from, glTF
// animations (keyframed node translation, rotation, scale and morph
// weights), skins and morph targets, and poseScene, which evaluates them at a
// time and writes the posed, flattened scene.
//
// Ownership: everything here is held by value in a Scene (scene.h:
// Scene::nodes, root_nodes, animations, skins; Mesh::morph_targets, joints,
// joint weights). Indices are into the arrays of the same Scene. Units:
// seconds for key times, the scene's own units (metres in glTF) for
// translations and position deltas, radians nowhere (rotations are unit
// quaternions). The loader (gltf.h) fills all of it and has checked every
// index and count; poseScene checks them again (a scene built in code is
// untrusted too) and returns ErrorKind::Scene rather than read out of range.
//
// The flattened data (Scene::instances' object_to_world, cameras, lights,
// mesh vertices) is always the bind pose: the nodes' own transforms from the
// file, unskinned and unmorphed vertices. poseScene never changes its
// input; docs/scene-conventions.md ("Animation") states the rules.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include <tessera/error.h>
#include <tessera/math.h>

namespace tessera {

struct Scene;

using DMat4 = glm::dmat4;
using DQuat = glm::dquat;  // glm's constructor order is (w, x, y, z)

// One node of the file's hierarchy (every node of the file, in file order,
// whether or not the scene drawn reaches it). Its local transform is either
// a matrix or translation * rotation * scale (glTF 2.0 3.5.3); animations
// only target TRS nodes.
struct Node {
  std::string name;
  int32_t parent = -1;             // index in Scene::nodes, -1 for a root
  std::vector<uint32_t> children;  // indices in Scene::nodes, in file order
  bool has_matrix = false;
  DMat4 matrix{1.0};               // the local matrix when has_matrix
  DVec3 translation{0.0};
  DQuat rotation{1.0, 0.0, 0.0, 0.0};  // unit quaternion
  DVec3 scale{1.0};
  // The node's world matrix: the bind pose in a loaded scene, the pose at
  // the time in poseScene's output. Only nodes reached from a root are set.
  DMat4 world{1.0};

  // What the node carries (filled only for nodes of the scene drawn):
  int32_t mesh = -1;                // glTF mesh index (-1: none)
  std::vector<uint32_t> instances;  // its Scene::instances (one per primitive drawn)
  int32_t camera = -1;              // index in Scene::cameras, -1: none
  std::vector<uint32_t> lights;     // indices in Scene::lights (0 or 1 from glTF)
  int32_t skin = -1;                // index in Scene::skins, -1: not skinned
  // Morph weights: the node's `weights`, else its mesh's, else zeros; one
  // per morph target of the mesh. Animated by the "weights" path.
  std::vector<float> weights;

  // The local matrix, T * R * S (or `matrix`).
  DMat4 localMatrix() const;
};

// One morph target of a Mesh: per-vertex deltas, each empty (no delta) or
// one per position. TANGENT deltas are not read.
struct MorphTarget {
  std::vector<Vec3> positions;  // added to Mesh::positions, times the weight
  std::vector<Vec3> normals;    // added to Mesh::normals (then renormalized)
};

// A skin (glTF 2.0 3.8): joint nodes and their inverse bind matrices.
struct Skin {
  std::string name;
  std::vector<uint32_t> joints;      // indices in Scene::nodes
  std::vector<Mat4> inverse_bind;    // one per joint (identity when the file has none)
  int32_t skeleton = -1;             // the file's skeleton root (informational), -1: none
};

enum class Interpolation { Step, Linear, CubicSpline };
enum class AnimationPath { Translation, Rotation, Scale, Weights };

// Keyframes: `input` holds key times in seconds, non-decreasing; `output`
// holds, per key, `components` values (3 for translation and scale, 4 for a
// rotation quaternion as x, y, z, w, the morph target count for weights).
// CUBICSPLINE keys hold three such groups, in-tangent, value, out-tangent
// (glTF 2.0 Appendix C); tangents are per second, so they are scaled by the
// key interval when sampled.
struct AnimationSampler {
  std::vector<float> input;
  std::vector<float> output;
  uint32_t components = 0;
  Interpolation interpolation = Interpolation::Linear;
};

struct AnimationChannel {
  uint32_t sampler = 0;  // index in Animation::samplers
  uint32_t node = 0;     // index in Scene::nodes
  AnimationPath path = AnimationPath::Translation;
};

struct Animation {
  std::string name;
  std::vector<AnimationSampler> samplers;
  std::vector<AnimationChannel> channels;
};

// Which animations play: all (the default), one by name, or one by index in
// Scene::animations.
struct AnimationSelection {
  enum class Kind { All, Name, Index };
  Kind kind = Kind::All;
  std::string name;
  uint32_t index = 0;

  static AnimationSelection all() { return {}; }
  static AnimationSelection byName(std::string n) { return {Kind::Name, std::move(n), 0}; }
  static AnimationSelection byIndex(uint32_t i) { return {Kind::Index, {}, i}; }
};

// "all", a decimal index ("0", "12") or a name, as `--animation` takes it.
// ErrorKind::Usage for an empty string.
Expected<AnimationSelection> parseAnimationSelection(const std::string& text);

// The indices in scene.animations that `which` selects, in order.
// ErrorKind::Usage naming the scene's animations when a name or index
// matches none (All on a scene without animations selects nothing).
Expected<std::vector<uint32_t>> selectAnimations(const Scene& scene,
                                                 const AnimationSelection& which);

// The time span the selected animations' keys cover, in seconds: the
// smallest first key and the largest last key; nullopt when they have no
// keys (or none is selected). Errors as selectAnimations.
struct TimeRange {
  double start = 0.0, end = 0.0;
};
Expected<std::optional<TimeRange>> animationTimeRange(const Scene& scene,
                                                      const AnimationSelection& which);

// Whether the scene has anything that poseScene changes with time: any
// animation. (Without animations the pose is the bind pose for every time,
// and the flattened data is drawn as it is.)
bool sceneIsAnimated(const Scene& scene);

// One sampler's value at `time` seconds into `out` (resized to components):
// STEP holds the key at or before the time; LINEAR interpolates linearly
// (rotations: spherical linear interpolation, slerp, along the shorter arc);
// CUBICSPLINE is the Hermite spline with tangents scaled by the key interval
// (rotations normalized after). Before the first key the first value holds,
// after the last the last value. `rotation`: the values are quaternions.
// The sampler must be well formed (as loaded); returns false when not.
bool sampleAnimation(const AnimationSampler& sampler, double time, bool rotation,
                     std::vector<double>& out);

// The scene posed at `time_seconds` with the animations `which` selects:
// `out` becomes a static scene (no animations, skins or morph data) whose
// nodes hold the sampled local transforms and world matrices, whose
// instances, cameras and lights follow their nodes, and whose morphed or
// skinned meshes hold posed vertices (morph deltas, then linear blend
// skinning with joint matrices world(joint) * inverseBind; normals and
// tangents renormalized; a skinned instance's object_to_world becomes the
// identity, since skinned vertices are placed by the joints alone and the
// mesh node's own transform is ignored, glTF 2.0 3.8.2). Channels are
// applied in animation order, so of two animations that target the same node
// and path the later wins. scene.camera follows its node when it is a copy of
// one of scene.cameras (the loader's choice, or selectCamera's); a camera set
// by hand stays where it is. `out` may be reused from frame to frame (its
// buffers are kept); it must not be `scene`. The result depends only on the
// scene, the time and the selection.
Status poseScene(const Scene& scene, double time_seconds, const AnimationSelection& which,
                 Scene& out);

}  // namespace tessera
