// Animation evaluation (animation.h) on scenes built here: sampling of every
// interpolation and path against values computed by hand, the hierarchy,
// cameras and lights that follow their nodes, morph targets and linear blend
// skinning against closed-form positions, animation selection, and
// malformed scenes that must give errors. Every expected number is worked
// out in the comments, not by the code under test.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <tessera/animation.h>
#include <tessera/scene.h>

namespace tessera {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

AnimationSampler sampler(Interpolation interp, std::vector<float> input,
                         std::vector<float> output, uint32_t components) {
  AnimationSampler s;
  s.interpolation = interp;
  s.input = std::move(input);
  s.output = std::move(output);
  s.components = components;
  return s;
}

std::vector<double> sample(const AnimationSampler& s, double t, bool rotation = false) {
  std::vector<double> out;
  EXPECT_TRUE(sampleAnimation(s, t, rotation, out)) << "t = " << t;
  return out;
}

void expectNear(const std::vector<double>& got, const std::vector<double>& want,
                double tol = 1e-6) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], tol) << "component " << i;
}

void expectVec3(const Vec3& got, const Vec3& want, float tol = 1e-5f) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

// A quaternion as glTF stores it (x, y, z, w) for a turn of `degrees` about z.
std::vector<float> zTurn(double degrees) {
  const double h = degrees * kDeg / 2;
  return {0.0f, 0.0f, static_cast<float>(std::sin(h)), static_cast<float>(std::cos(h))};
}

TEST(AnimationSampling, StepHoldsTheKeyAtOrBeforeTheTime) {
  const AnimationSampler s =
      sampler(Interpolation::Step, {0, 1, 2}, {0, 0, 0, 1, 2, 3, 5, 5, 5}, 3);
  expectNear(sample(s, -1.0), {0, 0, 0});   // before the first key: the first value
  expectNear(sample(s, 0.5), {0, 0, 0});
  expectNear(sample(s, 1.0), {1, 2, 3});
  expectNear(sample(s, 1.999), {1, 2, 3});
  expectNear(sample(s, 2.0), {5, 5, 5});
  expectNear(sample(s, 7.0), {5, 5, 5});    // after the last: the last
}

TEST(AnimationSampling, LinearVectorsUseTheKeyInterval) {
  // Keys at 1 s and 3 s: at 1.5 s, u = 0.25: (0,0,0) + 0.25 (4,8,-4) = (1,2,-1).
  const AnimationSampler s = sampler(Interpolation::Linear, {1, 3}, {0, 0, 0, 4, 8, -4}, 3);
  expectNear(sample(s, 1.5), {1, 2, -1});
  expectNear(sample(s, 2.0), {2, 4, -2});
  expectNear(sample(s, 0.0), {0, 0, 0});
  expectNear(sample(s, 9.0), {4, 8, -4});
  // One key: held at every time.
  const AnimationSampler one = sampler(Interpolation::Linear, {0.5f}, {7, 8, 9}, 3);
  expectNear(sample(one, 0.0), {7, 8, 9});
  expectNear(sample(one, 3.0), {7, 8, 9});
}

TEST(AnimationSampling, LinearRotationIsSlerpNotNlerp) {
  // Identity to 90 degrees about z over 1 s. Slerp at u = 0.25 is 22.5 degrees:
  // (0, 0, sin 11.25, cos 11.25). Nlerp would give 2 atan(0.1768/0.9268) = 21.6.
  std::vector<float> out = {0, 0, 0, 1};
  const std::vector<float> q1 = zTurn(90);
  out.insert(out.end(), q1.begin(), q1.end());
  const AnimationSampler s = sampler(Interpolation::Linear, {0, 1}, out, 4);
  const double h = 11.25 * kDeg;
  expectNear(sample(s, 0.25, true), {0, 0, std::sin(h), std::cos(h)}, 1e-6);
}

TEST(AnimationSampling, LinearRotationTakesTheShorterArcAcrossTheHemisphereFlip) {
  // 20 degrees about z, then 80 degrees stored negated (w < 0: the same
  // rotation from the other hemisphere). Halfway is 50 degrees, not the
  // long way round: (0, 0, sin 25, cos 25) up to sign.
  std::vector<float> out = zTurn(20);
  for (float v : zTurn(80)) out.push_back(-v);
  const AnimationSampler s = sampler(Interpolation::Linear, {0, 2}, out, 4);
  std::vector<double> q = sample(s, 1.0, true);
  const double sign = q[3] < 0 ? -1.0 : 1.0;
  for (double& v : q) v *= sign;
  expectNear(q, {0, 0, std::sin(25 * kDeg), std::cos(25 * kDeg)}, 1e-6);
  // A quarter of the way: 20 + 0.25 * 60 = 35 degrees.
  q = sample(s, 0.5, true);
  const double sign2 = q[3] < 0 ? -1.0 : 1.0;
  for (double& v : q) v *= sign2;
  expectNear(q, {0, 0, std::sin(17.5 * kDeg), std::cos(17.5 * kDeg)}, 1e-6);
}

TEST(AnimationSampling, CubicSplineScalesTangentsByTheKeyInterval) {
  // Keys at 1 s and 3 s (dt = 2). Per key: in-tangent, value, out-tangent.
  // v0 = 0, b0 = (1,0,0); v1 = (2,4,0), a1 = (0,2,6).
  // p(u) = h00 v0 + h10 dt b0 + h01 v1 + h11 dt a1.
  const AnimationSampler s = sampler(Interpolation::CubicSpline, {1, 3},
                                     {9, 9, 9, 0, 0, 0, 1, 0, 0,    //
                                      0, 2, 6, 2, 4, 0, 9, 9, 9},  //
                                     3);
  // u = 0.5: h = (0.5, 0.125, 0.5, -0.125):
  // x = 0.125*2*1 + 0.5*2 = 1.25; y = 0.5*4 - 0.125*2*2 = 1.5; z = -0.125*2*6 = -1.5.
  expectNear(sample(s, 2.0), {1.25, 1.5, -1.5});
  // u = 0.25: h = (0.84375, 0.140625, 0.15625, -0.046875):
  // x = 0.28125 + 0.3125 = 0.59375; y = 0.625 - 0.1875 = 0.4375; z = -0.5625.
  expectNear(sample(s, 1.5), {0.59375, 0.4375, -0.5625});
  // Held outside: the values, never the tangents (the 9s).
  expectNear(sample(s, 0.0), {0, 0, 0});
  expectNear(sample(s, 5.0), {2, 4, 0});
}

TEST(AnimationSampling, CubicSplineRotationIsNormalized) {
  // Zero tangents, identity to 90 degrees about z: at u = 0.5 the spline is
  // (q0 + q1) / 2, normalized: 45 degrees.
  std::vector<float> out = {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0};
  const std::vector<float> q1 = zTurn(90);
  out.insert(out.end(), {0, 0, 0, 0});
  out.insert(out.end(), q1.begin(), q1.end());
  out.insert(out.end(), {0, 0, 0, 0});
  const AnimationSampler s = sampler(Interpolation::CubicSpline, {0, 1}, out, 4);
  expectNear(sample(s, 0.5, true), {0, 0, std::sin(22.5 * kDeg), std::cos(22.5 * kDeg)}, 1e-6);
}

TEST(AnimationSampling, WeightsHaveOneComponentPerTarget) {
  const AnimationSampler s = sampler(Interpolation::Linear, {0, 1}, {0, 1, 1, 0}, 2);
  expectNear(sample(s, 0.25), {0.25, 0.75});
}

TEST(AnimationSampling, MalformedSamplersAreRefused) {
  std::vector<double> out;
  EXPECT_FALSE(sampleAnimation(sampler(Interpolation::Linear, {}, {}, 3), 0.0, false, out));
  EXPECT_FALSE(sampleAnimation(sampler(Interpolation::Linear, {0, 1}, {1, 2, 3}, 3), 0.5, false, out));
  EXPECT_FALSE(sampleAnimation(sampler(Interpolation::CubicSpline, {0, 1}, {1, 2, 3, 4, 5, 6}, 3),
                               0.5, false, out));
  EXPECT_FALSE(sampleAnimation(sampler(Interpolation::Linear, {0}, {1, 2, 3}, 3), 0.5, true, out));
}

// --- Poses of scenes built here ---------------------------------------------

Mesh triangle() {
  Mesh m;
  m.name = "tri";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.indices = {0, 1, 2};
  return m;
}

// Nodes: 0 root "parent" (animated translation), 1 child of 0 with a mesh
// instance at local (0, 0, 1), 2 root camera node, 3 root spot light node.
Scene baseScene() {
  Scene s;
  s.materials.push_back(Material{});
  s.meshes.push_back(triangle());
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  s.nodes.resize(4);
  s.nodes[0].name = "parent";
  s.nodes[0].children = {1};
  s.nodes[1].parent = 0;
  s.nodes[1].translation = DVec3(0, 0, 1);
  s.nodes[1].mesh = 0;
  s.nodes[1].instances = {0};
  s.nodes[2].camera = 0;
  s.nodes[2].translation = DVec3(0, 0, 5);
  s.nodes[3].lights = {0};
  s.root_nodes = {0, 2, 3};
  Camera cam;
  cam.name = "cam";
  cam.camera_to_world = glm::translate(Mat4(1.0f), Vec3(0, 0, 5));
  s.cameras = {cam};
  s.camera_indices = {0};
  s.camera = cam;
  Light light;
  light.type = LightType::Spot;
  s.lights = {light};
  return s;
}

Animation translate(uint32_t node, std::vector<float> times, std::vector<float> values,
                    std::string name = "") {
  Animation a;
  a.name = std::move(name);
  a.samplers.push_back(sampler(Interpolation::Linear, std::move(times), std::move(values), 3));
  a.channels.push_back(AnimationChannel{0, node, AnimationPath::Translation});
  return a;
}

TEST(PoseScene, InstancesFollowTheirAnimatedParents) {
  Scene s = baseScene();
  s.animations.push_back(translate(0, {0, 2}, {0, 0, 0, 4, -2, 0}));
  Scene out;
  ASSERT_TRUE(poseScene(s, 0.5, {}, out));
  // Parent at 0.25 (4,-2,0) = (1,-0.5,0); the child adds (0,0,1).
  expectVec3(Vec3(out.instances[0].object_to_world[3]), {1, -0.5f, 1});
  expectVec3(Vec3(out.nodes[1].world[3]), {1, -0.5f, 1});
  EXPECT_TRUE(out.animations.empty());
  // The input is untouched.
  EXPECT_EQ(s.instances[0].object_to_world, Mat4(1.0f));
}

TEST(PoseScene, CameraAndLightMoveWithTheirNodes) {
  Scene s = baseScene();
  s.animations.push_back(translate(2, {0, 1}, {0, 0, 5, 2, 0, 5}));
  // The light turns from 0 to 90 degrees about y: -z becomes -x.
  Animation turn;
  std::vector<float> out = {0, 0, 0, 1};
  const double h = 45 * kDeg;
  out.insert(out.end(), {0, static_cast<float>(std::sin(h)), 0, static_cast<float>(std::cos(h))});
  turn.samplers.push_back(sampler(Interpolation::Linear, {0, 1}, out, 4));
  turn.samplers.push_back(sampler(Interpolation::Step, {0}, {3, 4, 5}, 3));
  turn.channels.push_back(AnimationChannel{0, 3, AnimationPath::Rotation});
  turn.channels.push_back(AnimationChannel{1, 3, AnimationPath::Translation});
  s.animations.push_back(turn);
  Scene posed;
  ASSERT_TRUE(poseScene(s, 1.0, {}, posed));
  expectVec3(posed.cameras[0].eye(), {2, 0, 5});
  ASSERT_TRUE(posed.camera.has_value());
  expectVec3(posed.camera->eye(), {2, 0, 5});  // a copy of cameras[0] follows it
  expectVec3(posed.lights[0].position, {3, 4, 5});
  expectVec3(posed.lights[0].direction, {-1, 0, 0});
  ASSERT_TRUE(poseScene(s, 0.5, {}, posed));
  expectVec3(posed.camera->eye(), {1, 0, 5});
  // 45 degrees: -z turns to (-sin 45, 0, -cos 45).
  expectVec3(posed.lights[0].direction, {-std::sqrt(0.5f), 0, -std::sqrt(0.5f)});

  // A camera set by hand is not one of the file's: it stays.
  Camera mine;
  mine.name = "mine";
  mine.camera_to_world = glm::translate(Mat4(1.0f), Vec3(9, 9, 9));
  s.camera = mine;
  ASSERT_TRUE(poseScene(s, 1.0, {}, posed));
  expectVec3(posed.camera->eye(), {9, 9, 9});
}

TEST(PoseScene, MorphTargetsAddWeightedDeltas) {
  Scene s = baseScene();
  Mesh& m = s.meshes[0];
  MorphTarget t0, t1;
  t0.positions = {{1, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  t0.normals = {{1, 0, -1}, {0, 0, 0}, {0, 0, 0}};
  t1.positions = {{0, 0, 0}, {0, 2, 0}, {0, 0, 4}};
  m.morph_targets = {t0, t1};
  s.nodes[1].weights = {0, 0};
  Animation w;
  w.samplers.push_back(sampler(Interpolation::Linear, {0, 1}, {0, 0, 1, 0.5f}, 2));
  w.channels.push_back(AnimationChannel{0, 1, AnimationPath::Weights});
  s.animations.push_back(w);
  Scene out;
  ASSERT_TRUE(poseScene(s, 0.5, {}, out));
  // Weights (0.5, 0.25): v0 = (0.5,0,0), v1 = (1,0.5,0), v2 = (0,1,1).
  const Mesh& p = out.meshes[out.instances[0].mesh];
  expectVec3(p.positions[0], {0.5f, 0, 0});
  expectVec3(p.positions[1], {1, 0.5f, 0});
  expectVec3(p.positions[2], {0, 1, 1});
  // n0 = (0,0,1) + 0.5 (1,0,-1) = (0.5, 0, 0.5), renormalized.
  expectVec3(p.normals[0], {std::sqrt(0.5f), 0, std::sqrt(0.5f)});
  expectVec3(p.normals[1], {0, 0, 1});
  EXPECT_TRUE(p.morph_targets.empty());
  EXPECT_EQ(out.nodes[1].weights, (std::vector<float>{0.5f, 0.25f}));
  // Still placed by its node (not skinned).
  expectVec3(Vec3(out.instances[0].object_to_world[3]), {0, 0, 1});
}

// Two joints: node 4 at the origin, node 5 its child at (0, 1, 0), animated
// from no turn to 90 degrees about z. Inverse bind matrices are the inverse
// bind worlds. The mesh node (1) has a transform that skinning ignores.
Scene skinnedScene() {
  Scene s = baseScene();
  s.nodes.resize(6);
  s.nodes[4].children = {5};
  s.nodes[5].parent = 4;
  s.nodes[5].translation = DVec3(0, 1, 0);
  s.root_nodes.push_back(4);
  s.nodes[1].translation = DVec3(100, 0, 0);
  s.nodes[1].skin = 0;
  Skin skin;
  skin.joints = {4, 5};
  skin.inverse_bind = {Mat4(1.0f), glm::translate(Mat4(1.0f), Vec3(0, -1, 0))};
  s.skins.push_back(skin);
  Mesh& m = s.meshes[0];
  m.positions = {{0, 0, 0}, {1, 1, 0}, {1, 1, 0}};
  m.normals = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  m.joints0 = {{0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}};
  m.joint_weights0 = {{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}};
  Animation a;
  std::vector<float> out = {0, 0, 0, 1};
  const std::vector<float> q = zTurn(90);
  out.insert(out.end(), q.begin(), q.end());
  a.samplers.push_back(sampler(Interpolation::Linear, {0, 1}, out, 4));
  a.channels.push_back(AnimationChannel{0, 5, AnimationPath::Rotation});
  s.animations.push_back(a);
  return s;
}

TEST(PoseScene, LinearBlendSkinningMatchesClosedForm) {
  const Scene s = skinnedScene();
  Scene out;
  ASSERT_TRUE(poseScene(s, 1.0, {}, out));
  const Mesh& p = out.meshes[out.instances[0].mesh];
  // v0 on joint 0 (identity): stays at the origin, not at the node's (100,0,1).
  expectVec3(p.positions[0], {0, 0, 0});
  // v1 on joint 1: IBM (1,1,0) -> (1,0,0); R90z -> (0,1,0); T(0,1,0) -> (0,2,0).
  expectVec3(p.positions[1], {0, 2, 0});
  // v2 half and half: 0.5 (1,1,0) + 0.5 (0,2,0) = (0.5, 1.5, 0).
  expectVec3(p.positions[2], {0.5f, 1.5f, 0});
  // Normals: joint 1's turn takes x to y; half and half gives (1,1,0)/sqrt 2.
  expectVec3(p.normals[0], {1, 0, 0});
  expectVec3(p.normals[1], {0, 1, 0});
  expectVec3(p.normals[2], {std::sqrt(0.5f), std::sqrt(0.5f), 0});
  EXPECT_EQ(out.instances[0].object_to_world, Mat4(1.0f));
  EXPECT_TRUE(out.skins.empty());
  EXPECT_TRUE(p.joints0.empty());
  // At t = 0 the bind pose: every vertex where the mesh has it.
  ASSERT_TRUE(poseScene(s, 0.0, {}, out));
  expectVec3(out.meshes[0].positions[1], {1, 1, 0});
  expectVec3(out.meshes[0].positions[2], {1, 1, 0});
}

TEST(PoseScene, EightInfluencesUseBothJointSets) {
  // Eight root joints at (j, 0, 0) (identity inverse binds); one vertex at
  // the origin weighted 1/8 on each: it lands at the mean, (3.5, 0, 0). With
  // only the first set it would land at the mean of 0..3, 1.5, times 4/8.
  Scene s = baseScene();
  Skin skin;
  for (uint32_t j = 0; j < 8; ++j) {
    Node joint;
    joint.translation = DVec3(j, 0, 0);
    skin.joints.push_back(static_cast<uint32_t>(s.nodes.size()));
    s.nodes.push_back(joint);
    skin.inverse_bind.push_back(Mat4(1.0f));
  }
  s.skins = {skin};
  s.nodes[1].skin = 0;
  Mesh& m = s.meshes[0];
  m.joints0 = {{0, 1, 2, 3}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  m.joints1 = {{4, 5, 6, 7}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  m.joint_weights0 = {Vec4(0.125f), {1, 0, 0, 0}, {1, 0, 0, 0}};
  m.joint_weights1 = {Vec4(0.125f), Vec4(0.0f), Vec4(0.0f)};
  s.animations.push_back(translate(0, {0}, {0, 0, 0}));  // animated, so posed
  Scene out;
  ASSERT_TRUE(poseScene(s, 0.0, {}, out));
  expectVec3(out.meshes[0].positions[0], {3.5f, 0, 0});
  expectVec3(out.meshes[0].positions[1], {1, 0, 0});
}

TEST(PoseScene, SelectionPlaysAllOneByNameOrByIndex) {
  Scene s = baseScene();
  s.animations.push_back(translate(0, {0, 1}, {0, 0, 0, 1, 0, 0}, "slide"));
  s.animations.push_back(translate(2, {0, 1}, {0, 0, 5, 0, 3, 5}, "lift"));
  Scene out;
  ASSERT_TRUE(poseScene(s, 1.0, AnimationSelection::all(), out));
  expectVec3(Vec3(out.instances[0].object_to_world[3]), {1, 0, 1});
  expectVec3(out.cameras[0].eye(), {0, 3, 5});
  ASSERT_TRUE(poseScene(s, 1.0, AnimationSelection::byName("lift"), out));
  expectVec3(Vec3(out.instances[0].object_to_world[3]), {0, 0, 1});
  expectVec3(out.cameras[0].eye(), {0, 3, 5});
  ASSERT_TRUE(poseScene(s, 1.0, AnimationSelection::byIndex(0), out));
  expectVec3(Vec3(out.instances[0].object_to_world[3]), {1, 0, 1});
  expectVec3(out.cameras[0].eye(), {0, 0, 5});
  const Status missing = poseScene(s, 1.0, AnimationSelection::byName("jump"), out);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind, ErrorKind::Usage);
  EXPECT_NE(missing.error().message.find("\"lift\""), std::string::npos) << missing.error().message;
  EXPECT_FALSE(poseScene(s, 1.0, AnimationSelection::byIndex(2), out));

  Expected<AnimationSelection> p = parseAnimationSelection("all");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, AnimationSelection::Kind::All);
  p = parseAnimationSelection("1");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, AnimationSelection::Kind::Index);
  EXPECT_EQ(p->index, 1u);
  p = parseAnimationSelection("lift");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, AnimationSelection::Kind::Name);
  EXPECT_FALSE(parseAnimationSelection(""));

  Expected<std::optional<TimeRange>> range = animationTimeRange(s, {});
  ASSERT_TRUE(range);
  ASSERT_TRUE(range->has_value());
  EXPECT_EQ((*range)->start, 0.0);
  EXPECT_EQ((*range)->end, 1.0);
}

TEST(PoseScene, TheLaterAnimationWinsOnTheSameNodeAndPath) {
  Scene s = baseScene();
  s.animations.push_back(translate(0, {0}, {1, 0, 0}));
  s.animations.push_back(translate(0, {0}, {2, 0, 0}));
  Scene out;
  ASSERT_TRUE(poseScene(s, 0.0, {}, out));
  expectVec3(Vec3(out.instances[0].object_to_world[3]), {2, 0, 1});
}

TEST(PoseScene, AReusedOutputGivesTheSamePoseAsAFreshOne) {
  const Scene s = skinnedScene();
  Scene fresh, reused;
  ASSERT_TRUE(poseScene(s, 0.3, {}, fresh));
  for (double t : {0.9, 0.0, 0.3}) ASSERT_TRUE(poseScene(s, t, {}, reused));
  ASSERT_EQ(fresh.meshes.size(), reused.meshes.size());
  for (size_t m = 0; m < fresh.meshes.size(); ++m) {
    ASSERT_EQ(fresh.meshes[m].positions.size(), reused.meshes[m].positions.size());
    EXPECT_EQ(0, std::memcmp(fresh.meshes[m].positions.data(), reused.meshes[m].positions.data(),
                             fresh.meshes[m].positions.size() * sizeof(Vec3)));
    EXPECT_EQ(0, std::memcmp(fresh.meshes[m].normals.data(), reused.meshes[m].normals.data(),
                             fresh.meshes[m].normals.size() * sizeof(Vec3)));
  }
  EXPECT_EQ(fresh.instances[0].object_to_world, reused.instances[0].object_to_world);
  EXPECT_EQ(fresh.lights[0].direction, reused.lights[0].direction);
}

TEST(PoseScene, SharedMeshesArePosedPerInstance) {
  // Two nodes draw the same morphed mesh with different weights.
  Scene s = baseScene();
  MorphTarget t;
  t.positions = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  s.meshes[0].morph_targets = {t};
  s.nodes[1].weights = {1};
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  Node other;
  other.parent = 0;
  other.mesh = 0;
  other.instances = {1};
  other.weights = {0.5f};
  s.nodes.push_back(other);
  s.nodes[0].children.push_back(4);
  s.animations.push_back(translate(0, {0}, {0, 0, 0}));
  Scene out;
  ASSERT_TRUE(poseScene(s, 0.0, {}, out));
  ASSERT_NE(out.instances[0].mesh, out.instances[1].mesh);
  expectVec3(out.meshes[out.instances[0].mesh].positions[0], {0, 0, 1});
  expectVec3(out.meshes[out.instances[1].mesh].positions[0], {0, 0, 0.5f});
}

TEST(PoseScene, MalformedScenesGiveErrorsNotCrashes) {
  Scene out;
  {
    Scene s = baseScene();
    s.animations.push_back(translate(42, {0}, {0, 0, 0}));
    const Status st = poseScene(s, 0.0, {}, out);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().kind, ErrorKind::Scene);
  }
  {
    Scene s = baseScene();
    Animation a = translate(0, {0}, {0, 0, 0});
    a.channels[0].sampler = 3;
    s.animations.push_back(a);
    EXPECT_FALSE(poseScene(s, 0.0, {}, out));
  }
  {
    Scene s = baseScene();
    Animation a = translate(0, {0, 1}, {0, 0, 0});  // two keys, one value
    s.animations.push_back(a);
    EXPECT_FALSE(poseScene(s, 0.5, {}, out));
  }
  {
    Scene s = baseScene();
    s.nodes[0].children = {1, 1};  // a child listed twice
    s.animations.push_back(translate(0, {0}, {0, 0, 0}));
    EXPECT_FALSE(poseScene(s, 0.0, {}, out));
  }
  {
    Scene s = skinnedScene();
    s.meshes[0].joints0[1][0] = 7;  // past the skin's two joints
    EXPECT_FALSE(poseScene(s, 0.5, {}, out));
  }
  {
    Scene s = skinnedScene();
    s.skins[0].joints[1] = 99;
    EXPECT_FALSE(poseScene(s, 0.5, {}, out));
  }
  {
    Scene s = baseScene();
    MorphTarget short_target;
    short_target.positions.push_back(Vec3(1, 0, 0));  // one delta for 3 vertices
    s.meshes[0].morph_targets = {short_target};
    s.nodes[1].weights = {1};
    EXPECT_FALSE(poseScene(s, 0.5, {}, out));
  }
  {
    Scene s = baseScene();
    EXPECT_FALSE(poseScene(s, std::nan(""), {}, out));
    EXPECT_FALSE(poseScene(s, 0.0, {}, s));
  }
}

}  // namespace
}  // namespace tessera
