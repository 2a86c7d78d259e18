// glTF animation loading: the hierarchy, animations, skins, morph targets
// and joints that loadGltf keeps, their poses against closed-form values,
// bad files (indices, counts, types, KHR_animation_pointer) that must give
// errors naming the file and the JSON path, the shared sample models, and
// renders of an animated scene against a static scene placed by hand.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <tessera/animation.h>
#include <tessera/gltf.h>
#include <tessera/renderer.h>
#include <tessera/scene.h>

#include "base64.h"

namespace tessera {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kFloat = 5126;
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

void expectVec3(const Vec3& got, const Vec3& want, float tol = 1e-5f) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

// A glTF document with one embedded buffer: add() appends values (padded
// to 4 bytes) with a bufferView and an accessor, and returns the accessor.
struct Doc {
  json j = json::object();
  std::vector<uint8_t> bin;

  Doc() {
    j["asset"] = {{"version", "2.0"}};
    j["accessors"] = json::array();
    j["bufferViews"] = json::array();
  }

  template <class T>
  int add(const std::vector<T>& values, const char* type, int component_type,
          bool normalized = false) {
    const size_t offset = bin.size();
    const auto* raw = reinterpret_cast<const uint8_t*>(values.data());
    bin.insert(bin.end(), raw, raw + values.size() * sizeof(T));
    while (bin.size() % 4 != 0) bin.push_back(0);
    const size_t per = std::string(type) == "SCALAR" ? 1
                       : std::string(type) == "VEC2" ? 2
                       : std::string(type) == "VEC3" ? 3
                       : std::string(type) == "VEC4" ? 4
                                                     : 16;
    j["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    json acc = {{"bufferView", j["bufferViews"].size() - 1},
                {"componentType", component_type},
                {"count", values.size() / per},
                {"type", type}};
    if (normalized) acc["normalized"] = true;
    j["accessors"].push_back(acc);
    return static_cast<int>(j["accessors"].size() - 1);
  }

  std::string text() const {
    json out = j;
    out["buffers"] = json::array(
        {{{"byteLength", bin.size()},
          {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return out.dump();
  }
};

Expected<LoadedScene> load(const std::string& text, const std::string& name = "anim.gltf") {
  return loadGltfFromMemory(reinterpret_cast<const unsigned char*>(text.data()), text.size(), name,
                            fs::temp_directory_path());
}

std::vector<float> zTurn(double degrees) {
  const double h = degrees * kDeg / 2;
  return {0.0f, 0.0f, static_cast<float>(std::sin(h)), static_cast<float>(std::cos(h))};
}

// Nodes: 0 root (animated translation and scale) -> 1 (morphed triangle at
// local (0,0,1)); 2 camera (animated); 3 spot light (animated); 4 skinned
// triangle (its own transform ignored), joints 5 -> 6 (6 turns about z).
Doc animatedDoc() {
  Doc d;
  const int pos = d.add<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", kFloat);
  const int nrm = d.add<float>({0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", kFloat);
  const int t0 = d.add<float>({1, 0, 0, 0, 0, 0, 0, 0, 0}, "VEC3", kFloat);
  const int t1 = d.add<float>({0, 0, 0, 0, 2, 0, 0, 0, 4}, "VEC3", kFloat);
  const int skin_pos = d.add<float>({0, 0, 0, 1, 1, 0, 1, 1, 0}, "VEC3", kFloat);
  const int joints = d.add<uint8_t>({0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0}, "VEC4", kUnsignedByte);
  // Weights as normalized bytes: (255,0) and (128,128) -> normalized to sum 1.
  const int weights = d.add<uint8_t>({255, 0, 0, 0, 255, 0, 0, 0, 128, 128, 0, 0}, "VEC4",
                                     kUnsignedByte, true);
  std::vector<float> ibm(32, 0.0f);
  for (int k : {0, 5, 10, 15, 16, 21, 26, 31}) ibm[static_cast<size_t>(k)] = 1.0f;
  ibm[16 + 13] = -1.0f;  // inverse of T(0,1,0)
  const int ibm_acc = d.add<float>(ibm, "MAT4", kFloat);
  const int times = d.add<float>({0, 2}, "SCALAR", kFloat);
  const int slide = d.add<float>({0, 0, 0, 4, -2, 0}, "VEC3", kFloat);
  const int cam_times = d.add<float>({0, 1}, "SCALAR", kFloat);
  const int cam_keys = d.add<float>({0, 0, 5, 2, 0, 5}, "VEC3", kFloat);
  std::vector<float> turn = {0, 0, 0, 1};
  for (float v : zTurn(90)) turn.push_back(v);
  const int turn_keys = d.add<float>(turn, "VEC4", kFloat);
  // Weights, CUBICSPLINE over [0, 2]: per key in-tangents (2), values (2), out-tangents (2).
  const int weight_keys =
      d.add<float>({0, 0, 0, 0, 0, 0, /**/ 0, 0, 1, 0.5f, 0, 0}, "SCALAR", kFloat);
  const int light_keys = d.add<float>({0, 0, 0, 0, 4, 0}, "VEC3", kFloat);
  const int scale_keys = d.add<float>({1, 1, 1, 1, 1, 1}, "VEC3", kFloat);

  json& j = d.j;
  j["extensionsUsed"] = {"KHR_lights_punctual"};
  j["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "spot"}, {"intensity", 2.0}, {"spot", {{"outerConeAngle", 0.7}}}}};
  j["cameras"] = {{{"type", "perspective"},
                   {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}},
                   {"name", "cam"}}};
  j["meshes"] = {
      {{"primitives",
        {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}},
          {"targets", {{{"POSITION", t0}}, {{"POSITION", t1}}}}}}},
       {"weights", {0.25, 0.0}}},
      {{"primitives",
        {{{"attributes",
           {{"POSITION", skin_pos}, {"NORMAL", nrm}, {"JOINTS_0", joints},
            {"WEIGHTS_0", weights}}}}}}}};
  j["skins"] = {{{"joints", {5, 6}}, {"inverseBindMatrices", ibm_acc}, {"skeleton", 5}}};
  j["nodes"] = {
      {{"name", "root"}, {"children", {1}}},
      {{"name", "morphed"}, {"mesh", 0}, {"translation", {0, 0, 1}}, {"weights", {0.5, 0.0}}},
      {{"name", "camnode"}, {"camera", 0}, {"translation", {0, 0, 5}}},
      {{"name", "lamp"}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
      {{"name", "skinned"}, {"mesh", 1}, {"skin", 0}, {"translation", {100, 0, 0}}},
      {{"name", "joint0"}, {"children", {6}}},
      {{"name", "joint1"}, {"translation", {0, 1, 0}}}};
  j["scenes"] = {{{"nodes", {0, 2, 3, 4, 5}}}};
  j["scene"] = 0;
  j["animations"] = {
      {{"name", "move"},
       {"samplers",
        {{{"input", times}, {"output", slide}},
         {{"input", cam_times}, {"output", cam_keys}, {"interpolation", "STEP"}},
         {{"input", cam_times}, {"output", turn_keys}},
         {{"input", times}, {"output", weight_keys}, {"interpolation", "CUBICSPLINE"}},
         {{"input", times}, {"output", light_keys}}}},
       {"channels",
        {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
         {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}},
         {{"sampler", 2}, {"target", {{"node", 6}, {"path", "rotation"}}}},
         {{"sampler", 3}, {"target", {{"node", 1}, {"path", "weights"}}}},
         {{"sampler", 4}, {"target", {{"node", 3}, {"path", "translation"}}}}}}},
      {{"name", "grow"},
       {"samplers", {{{"input", times}, {"output", scale_keys}}}},
       {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "scale"}}}}}}}};
  return d;
}

TEST(AnimationGltf, LoadsHierarchyAnimationsSkinsAndMorphTargets) {
  Expected<LoadedScene> loaded = load(animatedDoc().text());
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Scene& s = loaded->scene;
  ASSERT_EQ(s.nodes.size(), 7u);
  EXPECT_EQ(s.root_nodes, (std::vector<uint32_t>{0, 2, 3, 4, 5}));
  EXPECT_EQ(s.nodes[1].parent, 0);
  EXPECT_EQ(s.nodes[0].children, (std::vector<uint32_t>{1}));
  EXPECT_EQ(s.nodes[1].translation, DVec3(0, 0, 1));
  EXPECT_EQ(s.nodes[1].weights, (std::vector<float>{0.5f, 0.0f}));  // the node's, not the mesh's
  ASSERT_EQ(s.nodes[1].instances.size(), 1u);
  ASSERT_EQ(s.nodes[4].instances.size(), 1u);
  EXPECT_EQ(s.nodes[2].camera, 0);
  EXPECT_EQ(s.nodes[3].lights, (std::vector<uint32_t>{0}));
  EXPECT_EQ(s.nodes[4].skin, 0);
  // The flattened bind pose is as before: the skinned node's own transform.
  expectVec3(Vec3(s.instances[s.nodes[4].instances[0]].object_to_world[3]), {100, 0, 0});

  ASSERT_EQ(s.animations.size(), 2u);
  EXPECT_EQ(s.animations[0].name, "move");
  ASSERT_EQ(s.animations[0].channels.size(), 5u);
  EXPECT_EQ(s.animations[0].channels[2].path, AnimationPath::Rotation);
  EXPECT_EQ(s.animations[0].channels[2].node, 6u);
  EXPECT_EQ(s.animations[0].samplers[1].interpolation, Interpolation::Step);
  EXPECT_EQ(s.animations[0].samplers[3].interpolation, Interpolation::CubicSpline);
  EXPECT_EQ(s.animations[0].samplers[3].components, 2u);
  EXPECT_EQ(s.animations[0].samplers[0].input, (std::vector<float>{0, 2}));

  ASSERT_EQ(s.skins.size(), 1u);
  EXPECT_EQ(s.skins[0].joints, (std::vector<uint32_t>{5, 6}));
  EXPECT_EQ(s.skins[0].skeleton, 5);
  expectVec3(Vec3(s.skins[0].inverse_bind[1][3]), {0, -1, 0});

  const Mesh& morphed = s.meshes[s.instances[s.nodes[1].instances[0]].mesh];
  ASSERT_EQ(morphed.morph_targets.size(), 2u);
  EXPECT_EQ(morphed.morph_weights, (std::vector<float>{0.25f, 0.0f}));
  expectVec3(morphed.morph_targets[1].positions[2], {0, 0, 4});
  const Mesh& skinned = s.meshes[s.instances[s.nodes[4].instances[0]].mesh];
  ASSERT_EQ(skinned.joints0.size(), 3u);
  EXPECT_EQ(skinned.joints0[2][1], 1);
  // 128/255 twice, normalized to sum 1.
  EXPECT_FLOAT_EQ(skinned.joint_weights0[2].x, 0.5f);
  EXPECT_FLOAT_EQ(skinned.joint_weights0[2].y, 0.5f);
  EXPECT_FLOAT_EQ(skinned.joint_weights0[0].x, 1.0f);
}

TEST(AnimationGltf, EightInfluencesReadBothSetsAndNormalizeAcrossThem) {
  Doc d = animatedDoc();
  const int j1 = d.add<uint16_t>({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", kUnsignedShort);
  // Set 0 weights (1 | 1 | 128/255 twice) plus set 1 (1 | 0 | 2).
  const int w1 = d.add<float>({1, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0}, "VEC4", kFloat);
  json& attrs = d.j["meshes"][1]["primitives"][0]["attributes"];
  attrs["JOINTS_1"] = j1;
  attrs["WEIGHTS_1"] = w1;
  Expected<LoadedScene> loaded = load(d.text());
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Scene& s = loaded->scene;
  const Mesh& m = s.meshes[s.instances[s.nodes[4].instances[0]].mesh];
  ASSERT_EQ(m.joints1.size(), 3u);
  EXPECT_EQ(m.joints1[0][0], 1);
  EXPECT_FLOAT_EQ(m.joint_weights0[0].x, 0.5f);
  EXPECT_FLOAT_EQ(m.joint_weights1[0].x, 0.5f);
  EXPECT_FLOAT_EQ(m.joint_weights0[1].x, 1.0f);
  // Vertex 2: 128/255 twice in set 0, 2 in set 1.
  EXPECT_NEAR(m.joint_weights1[2].x, 2.0 / (2.0 + 256.0 / 255.0), 1e-6);
  // Vertex 0 at the origin, half on joint 0 (stays) and half on joint 1,
  // which at t = 1 maps the origin to T(0,1,0) R90 T(0,-1,0) 0 = (1, 1, 0):
  // the blend is (0.5, 0.5, 0).
  Scene out;
  ASSERT_TRUE(poseScene(s, 1.0, {}, out));
  expectVec3(out.meshes[out.instances[s.nodes[4].instances[0]].mesh].positions[0], {0.5f, 0.5f, 0});

  Doc bad = animatedDoc();
  bad.j["meshes"][1]["primitives"][0]["attributes"].erase("JOINTS_0");
  bad.j["meshes"][1]["primitives"][0]["attributes"].erase("WEIGHTS_0");
  bad.j["meshes"][1]["primitives"][0]["attributes"]["JOINTS_1"] = j1;
  bad.j["meshes"][1]["primitives"][0]["attributes"]["WEIGHTS_1"] = w1;
  bad.bin = d.bin;
  bad.j["accessors"] = d.j["accessors"];
  bad.j["bufferViews"] = d.j["bufferViews"];
  Expected<LoadedScene> refused = load(bad.text());
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("JOINTS_1 without JOINTS_0"), std::string::npos)
      << refused.error().message;
}

TEST(AnimationGltf, PosesAtATimeMatchClosedForm) {
  Expected<LoadedScene> loaded = load(animatedDoc().text());
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Scene& s = loaded->scene;
  Scene out;
  ASSERT_TRUE(poseScene(s, 1.0, {}, out));
  // Root at t = 1 of [0, 2]: (2, -1, 0); the morphed child adds (0, 0, 1).
  expectVec3(Vec3(out.instances[s.nodes[1].instances[0]].object_to_world[3]), {2, -1, 1});
  // STEP camera: the key at 1 s, (2, 0, 5); scene.camera follows it.
  expectVec3(out.cameras[0].eye(), {2, 0, 5});
  expectVec3(out.camera->eye(), {2, 0, 5});
  // The light halfway from (0,0,0) to (0,4,0); it points down -z.
  expectVec3(out.lights[0].position, {0, 2, 0});
  expectVec3(out.lights[0].direction, {0, 0, -1});
  // Weights, cubic with zero tangents from (0,0) to (1,0.5) at u = 0.5:
  // h01 = 0.5, so (0.5, 0.25). v0 = (0,0,0) + 0.5 (1,0,0) = (0.5,0,0);
  // v2 = (0,1,0) + 0.25 (0,0,4) = (0,1,1).
  const Mesh& morphed = out.meshes[out.instances[s.nodes[1].instances[0]].mesh];
  expectVec3(morphed.positions[0], {0.5f, 0, 0});
  expectVec3(morphed.positions[2], {0, 1, 1});
  // Skinned, joint 1 fully turned 90 degrees at t = 1: (1,1,0) -> (0,2,0);
  // the half-and-half vertex -> (0.5,1.5,0); never at the node's (100,0,0).
  const Mesh& skinned = out.meshes[out.instances[s.nodes[4].instances[0]].mesh];
  expectVec3(skinned.positions[0], {0, 0, 0});
  expectVec3(skinned.positions[1], {0, 2, 0});
  expectVec3(skinned.positions[2], {0.5f, 1.5f, 0});
  EXPECT_EQ(out.instances[s.nodes[4].instances[0]].object_to_world, Mat4(1.0f));
  // "grow" alone: no translation, the scale holds 1.
  ASSERT_TRUE(poseScene(s, 1.0, AnimationSelection::byName("grow"), out));
  expectVec3(Vec3(out.instances[s.nodes[1].instances[0]].object_to_world[3]), {0, 0, 1});
  expectVec3(out.cameras[0].eye(), {0, 0, 5});
}

TEST(AnimationGltf, AStillSceneReposesToItsBindPose) {
  // Posing re-composes the hierarchy exactly as the loader flattened it.
  Doc d = animatedDoc();
  d.j["nodes"][0]["rotation"] = {0.0, std::sin(0.3), 0.0, std::cos(0.3)};
  d.j["nodes"][0]["scale"] = {1.5, 0.5, 2.0};
  Expected<LoadedScene> loaded = load(d.text());
  ASSERT_TRUE(loaded) << loaded.error().message;
  Scene still = loaded->scene;
  still.animations.clear();
  Scene out;
  ASSERT_TRUE(poseScene(still, 3.0, {}, out));
  const uint32_t i = still.nodes[1].instances[0];
  EXPECT_EQ(out.instances[i].object_to_world, still.instances[i].object_to_world);
  EXPECT_EQ(out.cameras[0].camera_to_world, still.cameras[0].camera_to_world);
}

// Loads `doc` changed by `edit` and expects a Scene error naming the file
// and containing `expected`.
void expectLoadError(const std::function<void(Doc&)>& edit, const std::string& expected) {
  Doc d = animatedDoc();
  edit(d);
  Expected<LoadedScene> loaded = load(d.text(), "bad.gltf");
  ASSERT_FALSE(loaded) << "expected an error containing: " << expected;
  EXPECT_EQ(loaded.error().kind, ErrorKind::Scene) << loaded.error().message;
  EXPECT_NE(loaded.error().message.find("bad.gltf: "), std::string::npos) << loaded.error().message;
  EXPECT_NE(loaded.error().message.find(expected), std::string::npos) << loaded.error().message;
}

TEST(AnimationGltf, BadFilesGiveErrorsNamingTheJsonPath) {
  expectLoadError([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["node"] = 42; },
                  "animations[0].channels[0].target.node refers to node 42");
  expectLoadError([](Doc& d) { d.j["animations"][0]["channels"][1]["sampler"] = 9; },
                  "animations[0].channels[1].sampler refers to sampler 9");
  expectLoadError([](Doc& d) { d.j["animations"][0]["samplers"][0]["input"] = 99; },
                  "animations[0].samplers[0].input refers to accessor 99");
  expectLoadError([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["path"] = "color"; },
                  "animations[0].channels[0].target.path \"color\"");
  expectLoadError([](Doc& d) { d.j["animations"][0]["samplers"][0]["interpolation"] = "BEZIER"; },
                  "animations[0].samplers[0].interpolation \"BEZIER\"");
  // The output of a translation must be VEC3: the time accessor is SCALAR.
  expectLoadError([](Doc& d) { d.j["animations"][0]["samplers"][0]["output"] = d.j["animations"][0]["samplers"][0]["input"]; },
                  "animations[0].samplers[0].output");
  // Too few values for the keys: CUBICSPLINE needs three per key.
  expectLoadError([](Doc& d) { d.j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"; },
                  "animations[0].samplers[0].output has 2 elements");
  expectLoadError(
      [](Doc& d) {
        const int t = d.add<float>({1, 0.5f}, "SCALAR", kFloat);
        d.j["animations"][0]["samplers"][0]["input"] = t;
      },
      "animations[0].samplers[0].input key 1");
  expectLoadError([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["path"] = "weights"; },
                  "animations[0].channels[0] animates the weights of nodes[0]");
  expectLoadError([](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; },
                  "which has a matrix");
  expectLoadError([](Doc& d) { d.j["nodes"][1]["weights"] = {1.0}; },
                  "nodes[1].weights has 1 weights");
  expectLoadError([](Doc& d) { d.j["skins"][0]["joints"] = {5}; },
                  "names joint 1 of 1");
  expectLoadError([](Doc& d) { d.j["skins"][0]["joints"][1] = 70; },
                  "skins[0].joints[1] refers to node 70");
  expectLoadError([](Doc& d) { d.j["meshes"][1]["primitives"][0]["attributes"].erase("WEIGHTS_0"); },
                  "meshes[1].primitives[0].attributes has JOINTS_0 without WEIGHTS_0");
  expectLoadError(
      [](Doc& d) {
        const int j = d.add<float>({0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0}, "VEC4", kFloat);
        d.j["meshes"][1]["primitives"][0]["attributes"]["JOINTS_0"] = j;
      },
      "meshes[1].primitives[0].attributes.JOINTS_0 (accessors[");
  expectLoadError(
      [](Doc& d) {
        const int m = d.add<float>(std::vector<float>(16, 0.0f), "MAT4", kFloat);
        d.j["skins"][0]["inverseBindMatrices"] = m;
      },
      "skins[0].inverseBindMatrices has 1 matrices for 2 joints");
  expectLoadError(
      [](Doc& d) {
        const int t = d.add<float>({0, 0}, "VEC2", kFloat);
        d.j["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = t;
      },
      "meshes[0].primitives[0].targets[0].POSITION");
  expectLoadError([](Doc& d) { d.j["meshes"][0]["weights"] = {1.0}; },
                  "meshes[0].weights has 1 weights for 2 morph targets");
}

TEST(AnimationGltf, AnimationPointerIsRefusedByName) {
  // KHR_animation_pointer: the channel's target has a pointer, no node.
  auto pointer = [](Doc& d) {
    d.j["animations"][0]["channels"].push_back(
        {{"sampler", 0},
         {"target",
          {{"path", "pointer"},
           {"extensions", {{"KHR_animation_pointer", {{"pointer", "/nodes/0/translation"}}}}}}}});
  };
  expectLoadError(
      [&](Doc& d) {
        pointer(d);
        d.j["extensionsUsed"].push_back("KHR_animation_pointer");
      },
      "extensionsUsed[1] uses the extension KHR_animation_pointer, which is not supported");
  expectLoadError(
      [&](Doc& d) {
        pointer(d);
        d.j["extensionsUsed"].push_back("KHR_animation_pointer");
        d.j["extensionsRequired"] = {"KHR_animation_pointer"};
      },
      "extensionsRequired[0] uses the extension KHR_animation_pointer");
}

TEST(AnimationGltf, MangledAnimationsNeverCrash) {
  // Every accessor index in each sampler and channel field, including
  // wrong-typed ones: an error or a scene, never a crash.
  const Doc base = animatedDoc();
  const int accessors = static_cast<int>(base.j["accessors"].size());
  int errors = 0, loads = 0;
  for (int a = 0; a < 5; ++a)
    for (const char* field : {"input", "output"})
      for (int k = -1; k <= accessors; ++k) {
        Doc d = base;
        d.j["animations"][0]["samplers"][static_cast<size_t>(a)][field] = k;
        Expected<LoadedScene> loaded = load(d.text());
        if (loaded) {
          ++loads;
          Scene out;
          (void)poseScene(loaded->scene, 0.7, {}, out);
        } else {
          ++errors;
        }
      }
  EXPECT_GT(errors, 0);
}

// --- Renders ----------------------------------------------------------------

// A quad facing +z at the origin (child of an animated root), a camera and a
// point light that move; translations only, with values exact in binary, so
// a scene placed by hand matches the pose bit for bit.
Doc renderDoc() {
  Doc d;
  const int pos = d.add<float>({-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, "VEC3", kFloat);
  const int idx = d.add<uint16_t>({0, 1, 2, 0, 2, 3}, "SCALAR", kUnsignedShort);
  const int times = d.add<float>({0, 1}, "SCALAR", kFloat);
  const int quad_keys = d.add<float>({0, 0, 0, 1, 0.5f, 0}, "VEC3", kFloat);
  const int cam_keys = d.add<float>({0, 0, 6, -1, 0, 4}, "VEC3", kFloat);
  const int light_keys = d.add<float>({2, 2, 2, -2, 1, 3}, "VEC3", kFloat);
  json& j = d.j;
  j["extensionsUsed"] = {"KHR_lights_punctual"};
  j["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"intensity", 20.0}}};
  j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}}};
  j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}}}}};
  j["nodes"] = {{{"children", {1}}},
                {{"mesh", 0}, {"translation", {0, 0, -0.5}}},
                {{"camera", 0}, {"translation", {0, 0, 6}}},
                {{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}},
                 {"translation", {2, 2, 2}}}};
  j["scenes"] = {{{"nodes", {0, 2, 3}}}};
  j["animations"] = {
      {{"samplers",
        {{{"input", times}, {"output", quad_keys}},
         {{"input", times}, {"output", cam_keys}},
         {{"input", times}, {"output", light_keys}}}},
       {"channels",
        {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
         {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}},
         {{"sampler", 2}, {"target", {{"node", 3}, {"path", "translation"}}}}}}}};
  return d;
}

bool sameImage(const Frame& a, const Frame& b) {
  const RgbaImage& x = a.images[0].image;
  const RgbaImage& y = b.images[0].image;
  if (x.width != y.width || x.height != y.height) return false;
  for (const auto plane : {&RgbaImage::r, &RgbaImage::g, &RgbaImage::b, &RgbaImage::a}) {
    const Plane<float>& p = x.*plane;
    const Plane<float>& q = y.*plane;
    if (p.size() != q.size() || std::memcmp(p.data(), q.data(), p.size() * sizeof(float)) != 0)
      return false;
  }
  return true;
}

TEST(AnimationRender, AnAnimatedSceneAtTEqualsAStaticScenePlacedByHand) {
  Expected<LoadedScene> loaded = load(renderDoc().text());
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Scene& animated = loaded->scene;
  RenderSettings settings;
  settings.width = 96;
  settings.height = 64;
  settings.threads = 2;
  settings.time = 0.25;
  Expected<Frame> posed = render(animated, settings);
  ASSERT_TRUE(posed) << posed.error().message;

  // At t = 0.25: root (0.25, 0.125, 0), so the quad at (0.25, 0.125, -0.5);
  // camera (-0.25, 0, 5.5); light (1, 1.75, 2.25).
  Scene still = animated;
  still.animations.clear();
  still.instances[0].object_to_world = glm::translate(Mat4(1.0f), Vec3(0.25f, 0.125f, -0.5f));
  still.cameras[0].camera_to_world = glm::translate(Mat4(1.0f), Vec3(-0.25f, 0.0f, 5.5f));
  still.camera = still.cameras[0];
  still.lights[0].position = Vec3(1.0f, 1.75f, 2.25f);
  RenderSettings at_zero = settings;
  at_zero.time = 0.0;
  Expected<Frame> by_hand = render(still, at_zero);
  ASSERT_TRUE(by_hand) << by_hand.error().message;
  EXPECT_TRUE(sameImage(*posed, *by_hand));

  // And the scene does move: t = 0 draws something else.
  Expected<Frame> start = render(animated, at_zero);
  ASSERT_TRUE(start);
  EXPECT_FALSE(sameImage(*posed, *start));
}

TEST(AnimationRender, FrameNAloneEqualsFrameNInASequence) {
  Expected<LoadedScene> loaded = load(renderDoc().text());
  ASSERT_TRUE(loaded) << loaded.error().message;
  RenderSettings settings;
  settings.width = 80;
  settings.height = 60;
  settings.time = 0.5;
  Expected<Frame> alone = render(loaded->scene, settings);
  ASSERT_TRUE(alone);
  Renderer renderer(2);
  Frame frame;
  for (double t : {0.0, 1.0 / 24, 2.0 / 24, 0.75, 0.5}) {
    settings.time = t;
    ASSERT_TRUE(renderer.render(loaded->scene, settings, frame));
  }
  EXPECT_TRUE(sameImage(*alone, frame));
  // A camera passed in the settings that is one of the scene's follows its
  // node like the scene's own: the same image as the scene's camera.
  RenderSettings with_camera = settings;
  with_camera.camera = loaded->scene.cameras[0];
  Scene no_camera = loaded->scene;
  no_camera.camera.reset();
  ASSERT_TRUE(renderer.render(no_camera, with_camera, frame));
  EXPECT_TRUE(sameImage(*alone, frame));
  // A camera of its own stays put: another image.
  with_camera.camera->camera_to_world[3] = Vec4(0.0f, 0.0f, 5.0f, 1.0f);
  ASSERT_TRUE(renderer.render(no_camera, with_camera, frame));
  EXPECT_FALSE(sameImage(*alone, frame));
  // An unknown animation is a usage error from the render.
  settings.animation = AnimationSelection::byName("nope");
  const Status s = renderer.render(loaded->scene, settings, frame);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind, ErrorKind::Usage);
}

// --- The animated default scene (assets/make_default_scene.py) ---------------

TEST(AnimationAssets, TheAnimatedRoomMovesItsCameraLampBallAndCube) {
  const fs::path dir = fs::path(TESSERA_SOURCE_DIR) / "assets" / "default";
  Expected<LoadedScene> still = loadGltf(dir / "room.gltf");
  Expected<LoadedScene> loaded = loadGltf(dir / "room_animated.gltf");
  ASSERT_TRUE(still) << still.error().message;
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Scene& s = loaded->scene;
  ASSERT_EQ(s.animations.size(), 1u);
  EXPECT_EQ(s.animations[0].name, "Shot");
  EXPECT_EQ(s.animations[0].channels.size(), 6u);
  Expected<std::optional<TimeRange>> range = animationTimeRange(s, {});
  ASSERT_TRUE(range);
  ASSERT_TRUE(range->has_value());
  EXPECT_EQ((*range)->start, 0.0);
  EXPECT_EQ((*range)->end, 2.0);
  // The same room: geometry, materials and lights as the still one.
  EXPECT_EQ(s.triangleCount(), still->scene.triangleCount());
  EXPECT_EQ(s.lights.size(), still->scene.lights.size());

  Scene a, b;
  ASSERT_TRUE(poseScene(s, 0.0, {}, a));
  ASSERT_TRUE(poseScene(s, 1.0, {}, b));
  ASSERT_TRUE(a.camera && b.camera);
  // The camera orbits (x from -sin 15 to 0 times the radius) and keeps
  // looking at the room's centre (0, 1.1, -1).
  EXPECT_LT(a.camera->eye().x, -2.0f);
  EXPECT_NEAR(b.camera->eye().x, 0.0f, 1e-4f);
  for (const Scene* p : {&a, &b}) {
    const Vec3 to_centre = glm::normalize(Vec3(0.0f, 1.1f, -1.0f) - p->camera->eye());
    EXPECT_GT(glm::dot(p->camera->forward(), to_centre), 0.9999f);
  }
  // The warm lamp (light 0) swings: at t = 0.5 it is out by 18 degrees, its
  // cord still 2.2 m long from the ceiling point.
  Scene swing;
  ASSERT_TRUE(poseScene(s, 0.5, {}, swing));
  const Vec3 pivot(-2.3f, 6.0f, -0.2f);
  EXPECT_NEAR(glm::length(swing.lights[0].position - pivot), 2.2f, 1e-4f);
  EXPECT_NEAR(swing.lights[0].position.x - pivot.x, 2.2f * std::sin(18 * kDeg), 1e-4f);
  EXPECT_NEAR(glm::length(a.lights[0].position - still->scene.lights[0].position), 0.0f, 1e-4f);
  // Every frame of the shot poses, and renders small.
  RenderSettings settings;
  settings.width = 48;
  settings.height = 27;
  settings.threads = 2;
  settings.time = 13.0 / 24.0;
  Expected<Frame> frame = render(s, settings);
  ASSERT_TRUE(frame) << frame.error().message;
  for (int f = 0; f <= 48; ++f) ASSERT_TRUE(poseScene(s, f / 24.0, {}, a)) << f;
}

// --- The shared sample models -----------------------------------------------

TEST(AnimationSamples, SampleModelsLoadTheirHierarchyAndPoseToTheBindPose) {
  const fs::path root = fs::path(TESSERA_SHARED_DIR) / "assets";
  if (!fs::is_directory(root)) GTEST_SKIP() << "no sample models: " << root << " is absent";
  int models = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    SCOPED_TRACE(entry.path().string());
    Expected<LoadedScene> loaded = loadGltf(entry.path());
    ASSERT_TRUE(loaded) << loaded.error().message;
    ++models;
    const Scene& s = loaded->scene;
    EXPECT_FALSE(s.nodes.empty());
    size_t placed = 0;
    for (const Node& n : s.nodes) placed += n.instances.size();
    EXPECT_EQ(placed, s.instances.size());  // every instance belongs to a node
    // None of them is animated today; posing at any time is the bind pose.
    Scene out;
    ASSERT_TRUE(poseScene(s, 1.5, {}, out));
    ASSERT_EQ(out.instances.size(), s.instances.size());
    for (size_t i = 0; i < s.instances.size(); ++i)
      EXPECT_EQ(out.instances[i].object_to_world, s.instances[i].object_to_world) << i;
    for (size_t i = 0; i < s.cameras.size(); ++i)
      EXPECT_EQ(out.cameras[i].camera_to_world, s.cameras[i].camera_to_world) << i;
    for (size_t i = 0; i < s.lights.size(); ++i) {
      EXPECT_EQ(out.lights[i].position, s.lights[i].position) << i;
      EXPECT_EQ(out.lights[i].direction, s.lights[i].direction) << i;
    }
  }
  EXPECT_GT(models, 0);
}

}  // namespace
}  // namespace tessera
