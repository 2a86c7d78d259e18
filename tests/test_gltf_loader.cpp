// loadGltf and computeVertexNormals against SCENES.md. Fixtures are small
// glTF files written by each test into its own temporary directory; every
// expected value is computed by hand here, not by the loader's code.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <tessera/gltf.h>
#include <tessera/renderer.h>
#include "scene/path_policy.h"
#include "render/frame_budget.h"
#include <tessera/gbuffer.h>
#include <tessera/scene.h>

#include "base64.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;

constexpr int kFloat = 5126;
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
const float kHalfSqrt2 = std::sqrt(0.5f);  // quaternion components of a 90 degree turn

void expectVec3Near(const Vec3& actual, const Vec3& expected, float tolerance = 1e-5f) {
  EXPECT_NEAR(actual.x, expected.x, tolerance) << "x";
  EXPECT_NEAR(actual.y, expected.y, tolerance) << "y";
  EXPECT_NEAR(actual.z, expected.z, tolerance) << "z";
}

Vec3 transformPoint(const Mat4& m, const Vec3& p) { return Vec3(m * Vec4(p, 1.0f)); }

template <class T>
void appendBytes(std::vector<uint8_t>& bytes, const T& value) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes.insert(bytes.end(), raw, raw + sizeof(T));
}

std::vector<uint8_t> floatBytes(const std::vector<float>& values) {
  std::vector<uint8_t> bytes;
  for (float v : values) appendBytes(bytes, v);
  return bytes;
}

std::vector<uint8_t> vec3Bytes(const std::vector<Vec3>& values) {
  std::vector<uint8_t> bytes;
  for (const Vec3& v : values) {
    appendBytes(bytes, v.x);
    appendBytes(bytes, v.y);
    appendBytes(bytes, v.z);
  }
  return bytes;
}

template <class T>
std::vector<uint8_t> intBytes(const std::vector<T>& values) {
  std::vector<uint8_t> bytes;
  for (T v : values) appendBytes(bytes, v);
  return bytes;
}

// The binary side of a fixture and the JSON arrays that describe it: each
// add* call appends bytes (padded to 4) to buffer 0, and a bufferView and an
// accessor over them.
class GltfBuilder {
 public:
  int addView(const std::vector<uint8_t>& bytes, const std::string& extra_fields = "") {
    const size_t offset = bin_.size();
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    views_.push_back(R"({"buffer":0,"byteOffset":)" + std::to_string(offset) + R"(,"byteLength":)" +
                     std::to_string(bytes.size()) + extra_fields + "}");
    return static_cast<int>(views_.size()) - 1;
  }
  int addViewJson(const std::string& json) {
    views_.push_back(json);
    return static_cast<int>(views_.size()) - 1;
  }
  int addAccessorJson(const std::string& json) {
    accessors_.push_back(json);
    return static_cast<int>(accessors_.size()) - 1;
  }
  int addAccessor(const std::vector<uint8_t>& bytes, int component_type, size_t count,
                  const std::string& type, const std::string& extra_fields = "") {
    const int view = addView(bytes);
    return addAccessorJson(R"({"bufferView":)" + std::to_string(view) + R"(,"componentType":)" +
                           std::to_string(component_type) + R"(,"count":)" + std::to_string(count) +
                           R"(,"type":")" + type + "\"" + extra_fields + "}");
  }
  int addVec3(const std::vector<Vec3>& values) {
    return addAccessor(vec3Bytes(values), kFloat, values.size(), "VEC3");
  }
  int addIndices16(const std::vector<uint16_t>& values) {
    return addAccessor(intBytes(values), kUnsignedShort, values.size(), "SCALAR");
  }

  // The whole glTF document: `body` holds the scene's own members. The
  // buffer is a data URI, an external file name, or (`uri` = "") the GLB chunk.
  std::string json(const std::string& body, const std::string& uri = "data-uri") const {
    std::string out = R"({"asset":{"version":"2.0"})";
    if (!body.empty()) out += "," + body;
    if (!views_.empty()) {
      out += R"(,"buffers":[{"byteLength":)" + std::to_string(bin_.size());
      if (uri == "data-uri") {
        out += R"(,"uri":"data:application/octet-stream;base64,)" + base64(bin_) + "\"";
      } else if (!uri.empty()) {
        out += R"(,"uri":")" + uri + "\"";
      }
      out += "}]," + array("bufferViews", views_) + "," + array("accessors", accessors_);
    }
    return out + "}";
  }

  // A binary glTF holding json(body, "") and the buffer as its BIN chunk.
  std::vector<uint8_t> glb(const std::string& body) const {
    std::string text = json(body, "");
    while (text.size() % 4 != 0) text += ' ';
    std::vector<uint8_t> bin = bin_;
    while (bin.size() % 4 != 0) bin.push_back(0);
    std::vector<uint8_t> out;
    const uint32_t total = static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size());
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    appendBytes(out, uint32_t{2});
    appendBytes(out, total);
    appendBytes(out, static_cast<uint32_t>(text.size()));
    appendBytes(out, uint32_t{0x4E4F534A});  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    appendBytes(out, static_cast<uint32_t>(bin.size()));
    appendBytes(out, uint32_t{0x004E4942});  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
  }

  const std::vector<uint8_t>& bin() const { return bin_; }

 private:
  static std::string array(const std::string& name, const std::vector<std::string>& items) {
    std::string out = "\"" + name + "\":[";
    for (size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + items[i];
    return out + "]";
  }

  std::vector<uint8_t> bin_;
  std::vector<std::string> views_;
  std::vector<std::string> accessors_;
};

// One scene, one node, one mesh with the given primitives; `more` adds members.
std::string oneMeshScene(const std::string& primitives, const std::string& more = "") {
  return R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"meshes":[{"primitives":[)" +
         primitives + "]}]" + more;
}

std::string primitive(int position, int indices = -1, const std::string& extra = "") {
  std::string out = R"({"attributes":{"POSITION":)" + std::to_string(position) + "}";
  if (indices >= 0) out += R"(,"indices":)" + std::to_string(indices);
  return out + extra + "}";
}

const std::vector<Vec3> kTriangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

class GltfLoader : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("tessera_gltf_" + std::string(info->test_suite_name()) +
                                        "_" + info->name() + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path write(const std::string& name, const std::string& content) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  fs::path write(const std::string& name, const std::vector<uint8_t>& bytes) const {
    return write(name, std::string(bytes.begin(), bytes.end()));
  }

  // Writes `json` as `name` and loads it; fails the test if it does not load.
  LoadedScene loadOk(const std::string& name, const std::string& json,
                     const LoadOptions& options = {}) const {
    Expected<LoadedScene> result = loadGltf(write(name, json), options);
    EXPECT_TRUE(result.ok()) << (result.ok() ? "" : result.error().message);
    return result.ok() ? std::move(result).value() : LoadedScene{};
  }

  // A refused file: ErrorKind::Scene, one line naming the file and `fragment`.
  static void expectRefused(const Expected<LoadedScene>& result, const std::string& file,
                            const std::string& fragment = "") {
    ASSERT_FALSE(result.ok());
    const std::string& message = result.error().message;
    EXPECT_EQ(result.error().kind, ErrorKind::Scene) << message;
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "want \"" << fragment << "\" in " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }

  static size_t countWarnings(const LoadedScene& loaded, const std::string& fragment) {
    size_t n = 0;
    for (const std::string& w : loaded.warnings) n += w.find(fragment) != std::string::npos;
    return n;
  }

  static const Light* findLight(const Scene& scene, const std::string& name) {
    for (const Light& light : scene.lights)
      if (light.name == name) return &light;
    return nullptr;
  }

  fs::path dir_;
};

// ---------------------------------------------------------------- geometry

TEST_F(GltfLoader, SingleTriangleRoundTrips) {
  GltfBuilder b;
  const std::vector<Vec3> normals = {{0, 0, 1}, {0.6f, 0, 0.8f}, {0, 0.6f, 0.8f}};
  const int pos = b.addVec3(kTriangle);
  const int nrm = b.addVec3(normals);
  const int idx = b.addIndices16({0, 1, 2});
  const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" +
                           std::to_string(nrm) + R"(},"indices":)" + std::to_string(idx) + "}";
  const LoadedScene loaded = loadOk("tri.gltf", b.json(oneMeshScene(prim)));
  const Scene& scene = loaded.scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& mesh = scene.meshes[0];
  ASSERT_EQ(mesh.positions.size(), 3u);
  ASSERT_EQ(mesh.normals.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    expectVec3Near(mesh.positions[i], kTriangle[i], 0.0f);
    expectVec3Near(mesh.normals[i], normals[i], 0.0f);
  }
  EXPECT_EQ(mesh.indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_TRUE(mesh.texcoords.empty());
  ASSERT_EQ(scene.instances.size(), 1u);
  EXPECT_EQ(scene.instances[0].mesh, 0u);
  EXPECT_EQ(scene.instances[0].object_to_world, Mat4(1.0f));
  EXPECT_EQ(scene.triangleCount(), 1u);
  EXPECT_FALSE(scene.camera.has_value());
  EXPECT_TRUE(scene.lights.empty());
  expectVec3Near(scene.ambient, Vec3(0.0f), 0.0f);
  EXPECT_EQ(scene.name, "tri");  // the file stem: the scene has no name
  EXPECT_TRUE(loaded.warnings.empty());
}

TEST_F(GltfLoader, SceneNameComesFromTheScene) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string body = R"("scenes":[{"name":"Lobby","nodes":[0]}],"nodes":[{"mesh":0}],)"
                           R"("meshes":[{"primitives":[)" +
                           primitive(pos) + "]}]";
  EXPECT_EQ(loadOk("a.gltf", b.json(body)).scene.name, "Lobby");
}

TEST_F(GltfLoader, ExternalBinBufferLoads) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  write("tri.bin", b.bin());
  const LoadedScene loaded = loadOk("tri.gltf", b.json(oneMeshScene(primitive(pos)), "tri.bin"));
  ASSERT_EQ(loaded.scene.meshes.size(), 1u);
  expectVec3Near(loaded.scene.meshes[0].positions[1], kTriangle[1], 0.0f);
}

TEST_F(GltfLoader, BinaryGlbLoads) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const fs::path path = write("tri.glb", b.glb(oneMeshScene(primitive(pos))));
  const Expected<LoadedScene> result = loadGltf(path);
  ASSERT_TRUE(result.ok()) << result.error().message;
  ASSERT_EQ(result->scene.meshes.size(), 1u);
  expectVec3Near(result->scene.meshes[0].positions[2], kTriangle[2], 0.0f);
}

TEST_F(GltfLoader, GlbContentIsDetectedWhateverTheExtension) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const fs::path path = write("binary.gltf", b.glb(oneMeshScene(primitive(pos))));
  const Expected<LoadedScene> result = loadGltf(path);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_EQ(result->scene.triangleCount(), 1u);
}

TEST_F(GltfLoader, ParentChildTrsComposes) {
  GltfBuilder b;
  const int pos = b.addVec3({{0, 1, 0}, {1, 0, 0}, {0, 0, 0}});
  // Parent: T = (1, 2, 3), R = 90 degrees about +Z, S = 2. Child: T = (1, 0, 0), S = (1, 3, 1).
  const std::string body = R"("scenes":[{"nodes":[0]}],"nodes":[)"
                           R"({"translation":[1,2,3],"rotation":[0,0,)" +
                           std::to_string(kHalfSqrt2) + "," + std::to_string(kHalfSqrt2) +
                           R"(],"scale":[2,2,2],"children":[1]},)"
                           R"({"translation":[1,0,0],"scale":[1,3,1],"mesh":0}],)"
                           R"("meshes":[{"primitives":[)" +
                           primitive(pos) + "]}]";
  const Scene scene = loadOk("trs.gltf", b.json(body)).scene;
  ASSERT_EQ(scene.instances.size(), 1u);
  const Mat4& m = scene.instances[0].object_to_world;
  // (0,1,0): child S -> (0,3,0), T -> (1,3,0); parent S -> (2,6,0), R -> (-6,2,0), T -> (-5,4,3).
  expectVec3Near(transformPoint(m, {0, 1, 0}), {-5, 4, 3}, 1e-4f);
  // (1,0,0): child -> (2,0,0); parent S -> (4,0,0), R -> (0,4,0), T -> (1,6,3).
  expectVec3Near(transformPoint(m, {1, 0, 0}), {1, 6, 3}, 1e-4f);
}

TEST_F(GltfLoader, NodeMatrixIsColumnMajor) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string body =
      R"("scenes":[{"nodes":[0]}],"nodes":[{"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 5,6,7,1],)"
      R"("mesh":0}],"meshes":[{"primitives":[)" +
      primitive(pos) + "]}]";
  const Scene scene = loadOk("matrix.gltf", b.json(body)).scene;
  ASSERT_EQ(scene.instances.size(), 1u);
  expectVec3Near(transformPoint(scene.instances[0].object_to_world, {0, 1, 0}), {5, 7, 7});
}

TEST_F(GltfLoader, MeshUsedByTwoNodesIsStoredOnce) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string body =
      R"("scenes":[{"nodes":[0,1]}],"nodes":[{"mesh":0},{"mesh":0,"translation":[10,0,0]}],)"
      R"("meshes":[{"primitives":[)" +
      primitive(pos) + "]}]";
  const Scene scene = loadOk("twice.gltf", b.json(body)).scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_EQ(scene.instances[0].mesh, 0u);
  EXPECT_EQ(scene.instances[1].mesh, 0u);
  expectVec3Near(transformPoint(scene.instances[0].object_to_world, {1, 0, 0}), {1, 0, 0});
  expectVec3Near(transformPoint(scene.instances[1].object_to_world, {1, 0, 0}), {11, 0, 0});
  EXPECT_EQ(scene.triangleCount(), 2u);
}

TEST_F(GltfLoader, MirroringNodeKeepsTriangleOrder) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const int idx = b.addIndices16({0, 1, 2});
  // The renderer reverses the winding by the determinant; the mesh is left as stored.
  const std::string body = R"("scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"scale":[-1,1,1]}],)"
                           R"("meshes":[{"primitives":[)" +
                           primitive(pos, idx) + "]}]";
  const Scene scene = loadOk("mirror.gltf", b.json(body)).scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(scene.instances.size(), 1u);
  EXPECT_LT(glm::determinant(scene.instances[0].object_to_world), 0.0f);
}

// A fan of two faces around vertex 0 with different normals and areas:
// face (0,1,2) has cross product (0,0,4), face (0,2,3) has (-2,0,0).
const std::vector<Vec3> kFan = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, -1}};
const std::vector<uint16_t> kFanIndices = {0, 1, 2, 0, 2, 3};

void expectFanNormals(const Mesh& mesh) {
  ASSERT_EQ(mesh.normals.size(), 4u);
  // Shared vertices: normalize((0,0,4) + (-2,0,0)) = (-2,0,4)/sqrt(20). An
  // unweighted average would give (-1,0,1)/sqrt(2) instead.
  const Vec3 shared = Vec3(-2, 0, 4) / std::sqrt(20.0f);
  expectVec3Near(mesh.normals[0], shared);
  expectVec3Near(mesh.normals[1], {0, 0, 1});
  expectVec3Near(mesh.normals[2], shared);
  expectVec3Near(mesh.normals[3], {-1, 0, 0});
}

TEST_F(GltfLoader, MissingNormalsAreAreaWeighted) {
  GltfBuilder b;
  const int pos = b.addVec3(kFan);
  const int idx = b.addIndices16(kFanIndices);
  const Scene scene = loadOk("fan.gltf", b.json(oneMeshScene(primitive(pos, idx)))).scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  expectFanNormals(scene.meshes[0]);
}

TEST(GltfMeshNormals, AreaWeightedOnUnequalFan) {
  Mesh mesh;
  mesh.positions = kFan;
  mesh.indices.assign(kFanIndices.begin(), kFanIndices.end());
  computeVertexNormals(mesh);
  expectFanNormals(mesh);
}

TEST(GltfMeshNormals, VertexOnNoFaceGetsPlusZ) {
  Mesh mesh;
  // Vertex 3 is on no face; vertices 0..2 form a degenerate (zero-area) face.
  mesh.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {5, 5, 5}};
  mesh.indices = {0, 1, 2};
  computeVertexNormals(mesh);
  ASSERT_EQ(mesh.normals.size(), 4u);
  for (const Vec3& n : mesh.normals) expectVec3Near(n, {0, 0, 1}, 0.0f);
}

TEST_F(GltfLoader, IndicesOfEveryUnsignedTypeAreRead) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const int i8 = b.addAccessor(intBytes<uint8_t>({0, 2, 1}), kUnsignedByte, 3, "SCALAR");
  const int i16 = b.addAccessor(intBytes<uint16_t>({1, 0, 2}), kUnsignedShort, 3, "SCALAR");
  const int i32 = b.addAccessor(intBytes<uint32_t>({2, 1, 0}), kUnsignedInt, 3, "SCALAR");
  const Scene scene =
      loadOk("types.gltf", b.json(oneMeshScene(primitive(pos, i8) + "," + primitive(pos, i16) +
                                               "," + primitive(pos, i32))))
          .scene;
  ASSERT_EQ(scene.meshes.size(), 3u);
  EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 2, 1}));
  EXPECT_EQ(scene.meshes[1].indices, (std::vector<uint32_t>{1, 0, 2}));
  EXPECT_EQ(scene.meshes[2].indices, (std::vector<uint32_t>{2, 1, 0}));
}

TEST_F(GltfLoader, MissingIndicesMeanSequentialVertices) {
  GltfBuilder b;
  const int pos = b.addVec3({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}});
  const Scene scene = loadOk("soup.gltf", b.json(oneMeshScene(primitive(pos)))).scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

TEST_F(GltfLoader, ByteStrideIsRespected) {
  GltfBuilder b;
  // Interleaved position, normal: 24 bytes per vertex.
  const std::vector<float> interleaved = {0, 0, 0, 0, 0, 1,  //
                                          1, 0, 0, 0, 1, 0,  //
                                          0, 1, 0, 1, 0, 0};
  const int view = b.addView(floatBytes(interleaved), R"(,"byteStride":24)");
  const std::string v = std::to_string(view);
  const int pos = b.addAccessorJson(R"({"bufferView":)" + v +
                                    R"(,"componentType":5126,"count":3,"type":"VEC3"})");
  const int nrm = b.addAccessorJson(R"({"bufferView":)" + v +
                                    R"(,"byteOffset":12,"componentType":5126,"count":3,)"
                                    R"("type":"VEC3"})");
  const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" +
                           std::to_string(nrm) + "}}";
  const Scene scene = loadOk("stride.gltf", b.json(oneMeshScene(prim))).scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& mesh = scene.meshes[0];
  expectVec3Near(mesh.positions[1], {1, 0, 0}, 0.0f);
  expectVec3Near(mesh.positions[2], {0, 1, 0}, 0.0f);
  expectVec3Near(mesh.normals[0], {0, 0, 1}, 0.0f);
  expectVec3Near(mesh.normals[1], {0, 1, 0}, 0.0f);
  expectVec3Near(mesh.normals[2], {1, 0, 0}, 0.0f);
}

TEST_F(GltfLoader, SparseAccessorReplacesElements) {
  GltfBuilder b;
  const int base = b.addView(vec3Bytes(kTriangle));
  const int indices = b.addView(intBytes<uint16_t>({1}));
  const int values = b.addView(vec3Bytes({{7, 8, 9}}));
  const int pos =
      b.addAccessorJson(R"({"bufferView":)" + std::to_string(base) +
                        R"(,"componentType":5126,"count":3,"type":"VEC3","sparse":{"count":1,)"
                        R"("indices":{"bufferView":)" +
                        std::to_string(indices) +
                        R"(,"componentType":5123},)"
                        R"("values":{"bufferView":)" +
                        std::to_string(values) + "}}}");
  const Scene scene = loadOk("sparse.gltf", b.json(oneMeshScene(primitive(pos)))).scene;
  ASSERT_EQ(scene.meshes.size(), 1u);
  expectVec3Near(scene.meshes[0].positions[0], kTriangle[0], 0.0f);
  expectVec3Near(scene.meshes[0].positions[1], {7, 8, 9}, 0.0f);
  expectVec3Near(scene.meshes[0].positions[2], kTriangle[2], 0.0f);
}

TEST_F(GltfLoader, TexcoordsAsFloatOrNormalizedShort) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const int uv_float = b.addAccessor(floatBytes({0.25f, 0.5f, 1, 0, 0, 1}), kFloat, 3, "VEC2");
  const int uv_short = b.addAccessor(intBytes<uint16_t>({0, 65535, 13107, 0, 65535, 32768}),
                                     kUnsignedShort, 3, "VEC2", R"(,"normalized":true)");
  auto prim = [&](int uv) {
    return R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"TEXCOORD_0":)" +
           std::to_string(uv) + "}}";
  };
  const Scene scene =
      loadOk("uv.gltf", b.json(oneMeshScene(prim(uv_float) + "," + prim(uv_short)))).scene;
  ASSERT_EQ(scene.meshes.size(), 2u);
  ASSERT_EQ(scene.meshes[0].texcoords.size(), 3u);
  EXPECT_EQ(scene.meshes[0].texcoords[0], Vec2(0.25f, 0.5f));
  EXPECT_EQ(scene.meshes[0].texcoords[2], Vec2(0, 1));
  ASSERT_EQ(scene.meshes[1].texcoords.size(), 3u);
  EXPECT_NEAR(scene.meshes[1].texcoords[0].y, 1.0f, 1e-6f);
  EXPECT_NEAR(scene.meshes[1].texcoords[1].x, 0.2f, 1e-6f);  // 13107 / 65535
  EXPECT_NEAR(scene.meshes[1].texcoords[2].y, 32768.0f / 65535.0f, 1e-6f);
}

TEST_F(GltfLoader, IndexCountNotMultipleOfThreeDropsRemainderWithWarning) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const int idx = b.addIndices16({0, 1, 2, 0});
  const LoadedScene loaded = loadOk("rest.gltf", b.json(oneMeshScene(primitive(pos, idx))));
  ASSERT_EQ(loaded.scene.meshes.size(), 1u);
  EXPECT_EQ(loaded.scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(countWarnings(loaded, "multiple of 3"), 1u);
}

TEST_F(GltfLoader, NonTriangleModesAreSkippedWithOneWarningPerMesh) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string lines = primitive(pos, -1, R"(,"mode":1)");
  const std::string points = primitive(pos, -1, R"(,"mode":0)");
  const std::string strip = primitive(pos, -1, R"(,"mode":5)");
  const std::string body = R"("scenes":[{"nodes":[0,1]}],"nodes":[{"mesh":0},{"mesh":1}],)"
                           R"("meshes":[{"primitives":[)" +
                           lines + "," + points + "," + primitive(pos) + R"(]},{"primitives":[)" +
                           strip + "]}]";
  const LoadedScene loaded = loadOk("modes.gltf", b.json(body));
  EXPECT_EQ(loaded.scene.meshes.size(), 1u);
  EXPECT_EQ(loaded.scene.instances.size(), 1u);
  EXPECT_EQ(countWarnings(loaded, "mode"), 2u);
  EXPECT_EQ(countWarnings(loaded, "meshes[0]"), 1u);
  EXPECT_EQ(countWarnings(loaded, "meshes[1]"), 1u);
}

// ---------------------------------------------------------------- materials

TEST_F(GltfLoader, MetallicRoughnessFallbackMatchesFormulas) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string materials =
      R"(,"materials":[)"
      R"({"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.4,0.2,1],"metallicFactor":0.25,)"
      R"("roughnessFactor":0.5},"emissiveFactor":[0.1,0.2,0.3]},)"
      R"({"pbrMetallicRoughness":{"baseColorFactor":[0.5,0.6,0.7,1],"metallicFactor":1,)"
      R"("roughnessFactor":0}},)"
      R"({"pbrMetallicRoughness":{"baseColorFactor":[0.2,0.4,0.6,1],"metallicFactor":0,)"
      R"("roughnessFactor":1}},)"
      R"({},)"
      R"({"pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0.3}}])";
  const Scene scene =
      loadOk("pbr.gltf", b.json(oneMeshScene(primitive(pos, -1, R"(,"material":0)"), materials)))
          .scene;
  ASSERT_EQ(scene.materials.size(), 5u);
  // B = (0.8,0.4,0.2), m = 0.25, rho = 0.5: kd = 0.75 B, ks = 0.03 + 0.25 B, ka = B,
  // alpha = 2/0.0625 - 2.
  const Material& m0 = scene.materials[0];
  expectVec3Near(m0.diffuse, {0.6f, 0.3f, 0.15f});
  expectVec3Near(m0.ambient, {0.8f, 0.4f, 0.2f});
  expectVec3Near(m0.specular, {0.23f, 0.13f, 0.08f});
  expectVec3Near(m0.emission, {0.1f, 0.2f, 0.3f});
  EXPECT_NEAR(m0.shininess, 30.0f, 1e-4f);
  // m = 1, rho = 0: no diffuse, ks = B, ka = B (a metal still takes ambient
  // light, in its base colour), alpha at its 2048 limit (not NaN or inf).
  const Material& m1 = scene.materials[1];
  expectVec3Near(m1.diffuse, {0, 0, 0});
  expectVec3Near(m1.ambient, {0.5f, 0.6f, 0.7f});
  expectVec3Near(m1.specular, {0.5f, 0.6f, 0.7f});
  EXPECT_EQ(m1.shininess, 2048.0f);
  // m = 0, rho = 1: kd = B, ks = 0.04, alpha = clamp(0, 1, 2048) = 1.
  const Material& m2 = scene.materials[2];
  expectVec3Near(m2.diffuse, {0.2f, 0.4f, 0.6f});
  expectVec3Near(m2.ambient, {0.2f, 0.4f, 0.6f});
  expectVec3Near(m2.specular, {0.04f, 0.04f, 0.04f});
  EXPECT_NEAR(m2.shininess, 1.0f, 1e-6f);
  // glTF defaults (B = 1, m = 1, rho = 1): kd = 0, ks = 1, ka = 1, alpha = 1.
  const Material& m3 = scene.materials[3];
  expectVec3Near(m3.diffuse, {0, 0, 0});
  expectVec3Near(m3.ambient, {1, 1, 1});
  expectVec3Near(m3.specular, {1, 1, 1});
  EXPECT_NEAR(m3.shininess, 1.0f, 1e-6f);
  // rho = 0.3: 2/0.0081 - 2 = 244.9136.
  EXPECT_NEAR(scene.materials[4].shininess, 244.9136f, 1e-2f);
  expectVec3Near(scene.materials[4].diffuse, {1, 1, 1});
}

TEST_F(GltfLoader, ExtrasPhongOverridesFieldsIndividually) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string pbr =
      R"("pbrMetallicRoughness":{"baseColorFactor":[0.8,0.4,0.2,1],"metallicFactor":0.25,)"
      R"("roughnessFactor":0.5})";
  const std::string materials =
      R"(,"materials":[{)" + pbr +
      R"(,"extras":{"phong":{"diffuse":[0.9,0.1,0.1],"shininess":7}}},{)" + pbr +
      R"(,"extras":{"phong":{"ambient":[0.1,0.2,0.3],"specular":[0.5,0.5,0.5],)"
      R"("emission":[1,0,0]}}}])";
  const Scene scene =
      loadOk("phong.gltf", b.json(oneMeshScene(primitive(pos, -1, R"(,"material":0)"), materials)))
          .scene;
  ASSERT_EQ(scene.materials.size(), 2u);
  const Material& m0 = scene.materials[0];
  expectVec3Near(m0.diffuse, {0.9f, 0.1f, 0.1f});
  expectVec3Near(m0.ambient, {0.8f, 0.4f, 0.2f});  // the mapped ka = B, not the diffuse override
  expectVec3Near(m0.specular, {0.23f, 0.13f, 0.08f});
  expectVec3Near(m0.emission, {0, 0, 0});
  EXPECT_EQ(m0.shininess, 7.0f);
  const Material& m1 = scene.materials[1];
  expectVec3Near(m1.diffuse, {0.6f, 0.3f, 0.15f});
  expectVec3Near(m1.ambient, {0.1f, 0.2f, 0.3f});
  expectVec3Near(m1.specular, {0.5f, 0.5f, 0.5f});
  expectVec3Near(m1.emission, {1, 0, 0});
  EXPECT_NEAR(m1.shininess, 30.0f, 1e-4f);
}

TEST_F(GltfLoader, AlphaModeCutoffAndDoubleSidedAreCopied) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string materials =
      R"(,"materials":[{"doubleSided":true,"alphaMode":"MASK","alphaCutoff":0.25},)"
      R"({"alphaMode":"BLEND"},{}])";
  const Scene scene =
      loadOk("alpha.gltf", b.json(oneMeshScene(primitive(pos, -1, R"(,"material":2)"), materials)))
          .scene;
  ASSERT_EQ(scene.materials.size(), 3u);
  EXPECT_TRUE(scene.materials[0].double_sided);
  EXPECT_EQ(scene.materials[0].alpha_mode, AlphaMode::Mask);
  EXPECT_EQ(scene.materials[0].alpha_cutoff, 0.25f);
  EXPECT_EQ(scene.materials[1].alpha_mode, AlphaMode::Blend);
  EXPECT_FALSE(scene.materials[2].double_sided);
  EXPECT_EQ(scene.materials[2].alpha_mode, AlphaMode::Opaque);
  EXPECT_EQ(scene.materials[2].alpha_cutoff, 0.5f);
  EXPECT_EQ(scene.meshes[0].material, 2u);
}

TEST_F(GltfLoader, PrimitivesWithoutMaterialShareOneDefault) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string materials = R"(,"materials":[{"name":"red"}])";
  const Scene scene =
      loadOk("default.gltf", b.json(oneMeshScene(primitive(pos) + "," + primitive(pos), materials)))
          .scene;
  ASSERT_EQ(scene.materials.size(), 2u);
  EXPECT_EQ(scene.materials[0].name, "red");
  const Material& fallback = scene.materials[1];
  EXPECT_EQ(fallback.name, "default");
  ASSERT_EQ(scene.meshes.size(), 2u);
  EXPECT_EQ(scene.meshes[0].material, 1u);
  EXPECT_EQ(scene.meshes[1].material, 1u);
  // B = 1, m = 1, rho = 1: ka = B = 1.
  expectVec3Near(fallback.diffuse, {0, 0, 0});
  expectVec3Near(fallback.ambient, {1, 1, 1});
  expectVec3Near(fallback.specular, {1, 1, 1});
  EXPECT_NEAR(fallback.shininess, 1.0f, 1e-6f);
}

TEST_F(GltfLoader, TexturesWhoseImagesDoNotDecodeAreRefused) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string more =
      R"(,"images":[{"uri":"data:image/png;base64,iVBORw0KGgo="},)"
      R"({"uri":"data:image/png;base64,iVBORw0KGgo="}],)"
      R"("textures":[{"source":0},{"source":1}],)"
      R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}},)"
      R"("emissiveTexture":{"index":1}}])";
  // The images are PNG signatures with nothing after them.
  Expected<LoadedScene> loaded = loadGltf(
      write("tex.gltf", b.json(oneMeshScene(primitive(pos, -1, R"(,"material":0)"), more))));
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.error().kind, ErrorKind::Scene);
  EXPECT_NE(loaded.error().message.find("tex.gltf: images[0]"), std::string::npos)
      << loaded.error().message;
}

// ---------------------------------------------------------------- lights

// Node `node` carrying light `light`.
std::string lightNode(int light, const std::string& transform = "") {
  return R"({"extensions":{"KHR_lights_punctual":{"light":)" + std::to_string(light) + "}}" +
         transform + "}";
}

std::string lightsExtension(const std::string& lights) {
  return R"("extensionsUsed":["KHR_lights_punctual"],"extensions":{"KHR_lights_punctual":)"
         R"({"lights":[)" +
         lights + "]}}";
}

TEST_F(GltfLoader, PunctualLightsFollowTheirNodes) {
  const std::string q = std::to_string(kHalfSqrt2);
  const std::string body =
      lightsExtension(R"({"type":"point","name":"bulb","color":[1,0.5,0.25],"intensity":2},)"
                      R"({"type":"spot","name":"spot","intensity":3,"range":10,)"
                      R"("spot":{"innerConeAngle":0.1,"outerConeAngle":0.5}},)"
                      R"({"type":"directional","name":"sun","color":[0.5,0.5,0.5]},)"
                      R"({"type":"spot","name":"plain","spot":{}})") +
      R"(,"scenes":[{"nodes":[0,1,3,4]}],"nodes":[)" + lightNode(0, R"(,"translation":[1,2,3])") +
      "," + R"({"translation":[0,0,5],"children":[2]},)" +
      // 90 degrees about +X turns -Z into +Y.
      lightNode(1, R"(,"translation":[1,0,0],"rotation":[)" + q + ",0,0," + q + "]") + "," +
      // 90 degrees about +Y turns -Z into -X.
      lightNode(2, R"(,"rotation":[0,)" + q + ",0," + q + "]") + "," + lightNode(3) + "]";
  const Scene scene = loadOk("lights.gltf", GltfBuilder().json(body)).scene;
  ASSERT_EQ(scene.lights.size(), 4u);

  const Light* bulb = findLight(scene, "bulb");
  ASSERT_NE(bulb, nullptr);
  EXPECT_EQ(bulb->type, LightType::Point);
  expectVec3Near(bulb->position, {1, 2, 3});
  expectVec3Near(bulb->diffuse, {2, 1, 0.5f});
  expectVec3Near(bulb->specular, {2, 1, 0.5f});
  expectVec3Near(bulb->ambient, {0, 0, 0});
  expectVec3Near(bulb->attenuation, {0, 0, 1});
  EXPECT_EQ(bulb->range, kInfinity);

  const Light* spot = findLight(scene, "spot");
  ASSERT_NE(spot, nullptr);
  EXPECT_EQ(spot->type, LightType::Spot);
  expectVec3Near(spot->position, {1, 0, 5});
  expectVec3Near(spot->direction, {0, 1, 0});
  expectVec3Near(spot->diffuse, {3, 3, 3});  // color defaults to white
  expectVec3Near(spot->attenuation, {0, 0, 1});
  EXPECT_EQ(spot->range, 10.0f);
  EXPECT_NEAR(spot->inner_cone, 0.1f, 1e-7f);
  EXPECT_NEAR(spot->outer_cone, 0.5f, 1e-7f);
  EXPECT_EQ(spot->spot_exponent, 0.0f);

  const Light* sun = findLight(scene, "sun");
  ASSERT_NE(sun, nullptr);
  EXPECT_EQ(sun->type, LightType::Distant);
  expectVec3Near(sun->direction, {-1, 0, 0});
  expectVec3Near(sun->diffuse, {0.5f, 0.5f, 0.5f});  // intensity defaults to 1

  const Light* plain = findLight(scene, "plain");
  ASSERT_NE(plain, nullptr);
  expectVec3Near(plain->direction, {0, 0, -1});
  EXPECT_EQ(plain->inner_cone, 0.0f);
  EXPECT_NEAR(plain->outer_cone, kPi / 4.0f, 1e-7f);
  EXPECT_EQ(plain->range, kInfinity);
}

TEST_F(GltfLoader, LightExtrasPhongOverridesFieldsIndividually) {
  const std::string body =
      lightsExtension(
          R"({"type":"spot","name":"s","intensity":4,"spot":{},"extras":{"phong":{)"
          R"("ambient":[0.1,0.2,0.3],"diffuse":[0.5,0.5,0.5],"attenuation":[1,0.09,0.032],)"
          R"("spotExponent":2}}})") +
      R"(,"scenes":[{"nodes":[0]}],"nodes":[)" + lightNode(0) + "]";
  const Scene scene = loadOk("phonglight.gltf", GltfBuilder().json(body)).scene;
  ASSERT_EQ(scene.lights.size(), 1u);
  const Light& light = scene.lights[0];
  expectVec3Near(light.ambient, {0.1f, 0.2f, 0.3f});
  expectVec3Near(light.diffuse, {0.5f, 0.5f, 0.5f});
  expectVec3Near(light.specular, {4, 4, 4});  // not overridden: C * I
  expectVec3Near(light.attenuation, {1, 0.09f, 0.032f});
  EXPECT_EQ(light.spot_exponent, 2.0f);
}

TEST_F(GltfLoader, UnknownLightTypeIsSkippedWithWarning) {
  const std::string body = lightsExtension(R"({"type":"area"},{"type":"point"})") +
                           R"(,"scenes":[{"nodes":[0,1]}],"nodes":[)" + lightNode(0) + "," +
                           lightNode(1) + "]";
  const LoadedScene loaded = loadOk("area.gltf", GltfBuilder().json(body));
  ASSERT_EQ(loaded.scene.lights.size(), 1u);
  EXPECT_EQ(loaded.scene.lights[0].type, LightType::Point);
  EXPECT_EQ(countWarnings(loaded, "\"area\""), 1u);
}

TEST_F(GltfLoader, SceneAmbientComesFromSceneExtras) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string body =
      R"("scenes":[{"nodes":[0],"extras":{"phong":{"ambient":[0.1,0.2,0.3]}}}],)"
      R"("nodes":[{"mesh":0}],"meshes":[{"primitives":[)" +
      primitive(pos) + "]}]";
  expectVec3Near(loadOk("ambient.gltf", b.json(body)).scene.ambient, {0.1f, 0.2f, 0.3f});
}

// ---------------------------------------------------------------- cameras

TEST_F(GltfLoader, CameraIsLowestIndexReachableNode) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  // Node 1 has a camera but is not in the scene; nodes 3 (visited first, as a
  // child of 0) and 2 are; node 2 has the lower index.
  const std::string body =
      R"("cameras":[{"type":"orthographic","orthographic":{"xmag":2,"ymag":1.5,"znear":0.5,)"
      R"("zfar":20}},{"type":"perspective","name":"chosen","perspective":{"yfov":0.5,)"
      R"("aspectRatio":1.5,"znear":0.1,"zfar":50}}],)"
      R"("scenes":[{"nodes":[0,2]}],"nodes":[{"mesh":0,"children":[3]},{"camera":0},)"
      R"({"camera":1,"translation":[0,0,5]},{"camera":0}],)"
      R"("meshes":[{"primitives":[)" +
      primitive(pos) + "]}]";
  const Scene scene = loadOk("cams.gltf", b.json(body)).scene;
  ASSERT_TRUE(scene.camera.has_value());
  const Camera& camera = *scene.camera;
  EXPECT_EQ(camera.name, "chosen");
  EXPECT_EQ(camera.projection, ProjectionType::Perspective);
  EXPECT_EQ(camera.yfov, 0.5f);
  ASSERT_TRUE(camera.aspect_ratio.has_value());
  EXPECT_EQ(*camera.aspect_ratio, 1.5f);
  EXPECT_EQ(camera.znear, 0.1f);
  EXPECT_EQ(camera.zfar, 50.0f);
  expectVec3Near(camera.eye(), {0, 0, 5});
  expectVec3Near(camera.forward(), {0, 0, -1});
}

TEST_F(GltfLoader, PerspectiveWithoutZfarIsInfinite) {
  const std::string body =
      R"("cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.01}}],)"
      R"("scenes":[{"nodes":[0]}],"nodes":[{"camera":0}])";
  const Scene scene = loadOk("inf.gltf", GltfBuilder().json(body)).scene;
  ASSERT_TRUE(scene.camera.has_value());
  EXPECT_EQ(scene.camera->zfar, kInfinity);
  EXPECT_FALSE(scene.camera->aspect_ratio.has_value());
  EXPECT_EQ(scene.camera->znear, 0.01f);
}

TEST_F(GltfLoader, OrthographicCameraFieldsAndPlacement) {
  const std::string q = std::to_string(kHalfSqrt2);
  // 90 degrees about +Y: the camera looks down -X from (1, 2, 3).
  const std::string body =
      R"("cameras":[{"type":"orthographic","orthographic":{"xmag":2,"ymag":1.5,"znear":0.5,)"
      R"("zfar":20}}],"scenes":[{"nodes":[0]}],"nodes":[{"camera":0,"translation":[1,2,3],)"
      R"("rotation":[0,)" +
      q + ",0," + q + "]}]";
  const Scene scene = loadOk("ortho.gltf", GltfBuilder().json(body)).scene;
  ASSERT_TRUE(scene.camera.has_value());
  const Camera& camera = *scene.camera;
  EXPECT_EQ(camera.projection, ProjectionType::Orthographic);
  EXPECT_EQ(camera.xmag, 2.0f);
  EXPECT_EQ(camera.ymag, 1.5f);
  EXPECT_EQ(camera.znear, 0.5f);
  EXPECT_EQ(camera.zfar, 20.0f);
  expectVec3Near(camera.eye(), {1, 2, 3});
  expectVec3Near(camera.forward(), {-1, 0, 0});
  expectVec3Near(camera.up(), {0, 1, 0});
}

// ---------------------------------------------------------------- scene choice

TEST_F(GltfLoader, SceneIndexSelectsTheScene) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string body =
      R"("scene":1,"scenes":[{"name":"first","nodes":[0]},{"name":"second","nodes":[1]}],)"
      R"("nodes":[{"mesh":0},{"mesh":0,"translation":[0,0,-4]}],)"
      R"("meshes":[{"primitives":[)" +
      primitive(pos) + "]}]";
  const std::string json = b.json(body);
  EXPECT_EQ(loadOk("scenes.gltf", json).scene.name, "second");  // the file's `scene`
  LoadOptions options;
  options.scene_index = 0;
  const Scene first = loadOk("scenes.gltf", json, options).scene;
  EXPECT_EQ(first.name, "first");
  ASSERT_EQ(first.instances.size(), 1u);
  EXPECT_EQ(first.instances[0].object_to_world, Mat4(1.0f));
  options.scene_index = 2;
  expectRefused(loadGltf(write("scenes.gltf", json), options), "scenes.gltf", "scene 2");
}

// ---------------------------------------------------------------- bad input

class GltfBadInput : public GltfLoader {};

TEST_F(GltfBadInput, NotJson) {
  expectRefused(loadGltf(write("garbage.gltf", "this is { not json")), "garbage.gltf");
}

TEST_F(GltfBadInput, JsonButNotGltf) {
  expectRefused(loadGltf(write("other.gltf", R"({"hello":"world","list":[1,2,3]})")), "other.gltf");
}

TEST_F(GltfBadInput, MissingFile) {
  expectRefused(loadGltf(dir_ / "nowhere.gltf"), "nowhere.gltf");
}

TEST_F(GltfBadInput, AccessorPastItsBufferView) {
  GltfBuilder b;
  const int view = b.addView(vec3Bytes(kTriangle));  // 36 bytes
  const int pos = b.addAccessorJson(R"({"bufferView":)" + std::to_string(view) +
                                    R"(,"componentType":5126,"count":4,"type":"VEC3"})");
  expectRefused(loadGltf(write("past.gltf", b.json(oneMeshScene(primitive(pos))))), "past.gltf",
                "accessors[0]");
}

TEST_F(GltfBadInput, AccessorOffsetPastItsBufferView) {
  GltfBuilder b;
  const int view = b.addView(vec3Bytes(kTriangle));
  const int pos = b.addAccessorJson(R"({"bufferView":)" + std::to_string(view) +
                                    R"(,"byteOffset":4,"componentType":5126,"count":3,)"
                                    R"("type":"VEC3"})");
  expectRefused(loadGltf(write("offset.gltf", b.json(oneMeshScene(primitive(pos))))), "offset.gltf",
                "runs past the end");
}

TEST_F(GltfBadInput, BufferViewPastItsBuffer) {
  GltfBuilder b;
  b.addView(vec3Bytes(kTriangle));  // the buffer has 36 bytes
  const int view = b.addViewJson(R"({"buffer":0,"byteOffset":24,"byteLength":36})");
  const int pos = b.addAccessorJson(R"({"bufferView":)" + std::to_string(view) +
                                    R"(,"componentType":5126,"count":1,"type":"VEC3"})");
  expectRefused(loadGltf(write("view.gltf", b.json(oneMeshScene(primitive(pos))))), "view.gltf",
                "bufferViews[1]");
}

TEST_F(GltfBadInput, AccessorThatDoesNotExist) {
  GltfBuilder b;
  b.addVec3(kTriangle);
  expectRefused(loadGltf(write("noacc.gltf", b.json(oneMeshScene(primitive(7))))), "noacc.gltf",
                "meshes[0].primitives[0].attributes.POSITION");
}

TEST_F(GltfBadInput, PositionsThatAreNotFloat) {
  GltfBuilder b;
  const int pos =
      b.addAccessor(intBytes<uint16_t>({0, 0, 0, 1, 0, 0, 0, 1, 0}), kUnsignedShort, 3, "VEC3");
  expectRefused(loadGltf(write("short.gltf", b.json(oneMeshScene(primitive(pos))))), "short.gltf",
                "componentType");
}

TEST_F(GltfBadInput, IndexPastVertexCount) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const int idx = b.addIndices16({0, 1, 3});
  expectRefused(loadGltf(write("index.gltf", b.json(oneMeshScene(primitive(pos, idx))))),
                "index.gltf", "meshes[0].primitives[0].indices");
}

TEST_F(GltfBadInput, NodeCycle) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string body =
      R"("scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"children":[1]},{"children":[0]}],)"
      R"("meshes":[{"primitives":[)" +
      primitive(pos) + "]}]";
  expectRefused(loadGltf(write("cycle.gltf", b.json(body))), "cycle.gltf", "cycle");
  const std::string self = R"("scenes":[{"nodes":[0]}],"nodes":[{"children":[0]}])";
  expectRefused(loadGltf(write("self.gltf", b.json(self))), "self.gltf", "nodes[0]");
}

TEST_F(GltfBadInput, NodeWithTwoParents) {
  const std::string body =
      R"("scenes":[{"nodes":[0,1]}],"nodes":[{"children":[2]},{"children":[2]},{}])";
  expectRefused(loadGltf(write("dag.gltf", GltfBuilder().json(body))), "dag.gltf", "nodes[2]");
}

TEST_F(GltfBadInput, NanInPositions) {
  GltfBuilder b;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int pos = b.addVec3({{0, 0, 0}, {1, nan, 0}, {0, 1, 0}});
  write("nan.bin", b.bin());
  expectRefused(loadGltf(write("nan.gltf", b.json(oneMeshScene(primitive(pos)), "nan.bin"))),
                "nan.gltf", "meshes[0].primitives[0].attributes.POSITION");
}

TEST_F(GltfBadInput, NegativeLightRange) {
  const std::string body = lightsExtension(R"({"type":"point","range":-1})") +
                           R"(,"scenes":[{"nodes":[0]}],"nodes":[)" + lightNode(0) + "]";
  expectRefused(loadGltf(write("range.gltf", GltfBuilder().json(body))), "range.gltf", "range");
}

TEST_F(GltfBadInput, LightAttenuationAllZero) {
  const std::string body =
      lightsExtension(R"({"type":"point","extras":{"phong":{"attenuation":[0,0,0]}}})") +
      R"(,"scenes":[{"nodes":[0]}],"nodes":[)" + lightNode(0) + "]";
  expectRefused(loadGltf(write("att.gltf", GltfBuilder().json(body))), "att.gltf",
                "lights[0].extras.phong.attenuation");
}

TEST_F(GltfBadInput, PhongDiffuseOfWrongShape) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  // tinygltf 2.7 drops empty objects, empty arrays and nulls from extras, so
  // those read as absent; every other wrong shape is refused.
  const std::string shapes[] = {"[1,2]", "[1,2,3,4]",  R"("red")",  R"([1,"2",3])",
                                "0.5",   R"({"r":1})", "[1e39,0,0]"};
  for (const std::string& shape : shapes) {
    SCOPED_TRACE(shape);
    const std::string materials =
        R"(,"materials":[{},{},{"extras":{"phong":{"diffuse":)" + shape + "}}}]";
    expectRefused(loadGltf(write("shape.gltf", b.json(oneMeshScene(primitive(pos), materials)))),
                  "shape.gltf", "materials[2].extras.phong.diffuse");
  }
}

TEST_F(GltfBadInput, PhongThatIsNotAnObject) {
  const std::string body = R"("scenes":[{"nodes":[],"extras":{"phong":[1,2,3]}}])";
  expectRefused(loadGltf(write("phong.gltf", GltfBuilder().json(body))), "phong.gltf",
                "scenes[0].extras.phong");
}

TEST_F(GltfBadInput, InvalidCameraValues) {
  const std::string perspectives[] = {R"({"yfov":0,"znear":0.1})", R"({"yfov":3.5,"znear":0.1})",
                                      R"({"yfov":1,"znear":-1})",
                                      R"({"yfov":1,"znear":1,"zfar":0.5})"};
  for (const std::string& p : perspectives) {
    SCOPED_TRACE(p);
    const std::string body = R"("cameras":[{"type":"perspective","perspective":)" + p +
                             R"(}],"scenes":[{"nodes":[0]}],"nodes":[{"camera":0}])";
    expectRefused(loadGltf(write("cam.gltf", GltfBuilder().json(body))), "cam.gltf",
                  "cameras[0].perspective");
  }
}

TEST_F(GltfBadInput, MissingBinFile) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  expectRefused(loadGltf(write("nobin.gltf", b.json(oneMeshScene(primitive(pos)), "gone.bin"))),
                "nobin.gltf", "gone.bin");
}

TEST_F(GltfBadInput, MissingImageFile) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string more = R"(,"images":[{"uri":"gone.png"}],"textures":[{"source":0}])";
  expectRefused(loadGltf(write("noimg.gltf", b.json(oneMeshScene(primitive(pos), more)))),
                "noimg.gltf", "image");
}

TEST_F(GltfBadInput, TruncatedGlb) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  std::vector<uint8_t> bytes = b.glb(oneMeshScene(primitive(pos)));
  for (size_t keep : {bytes.size() - 4, bytes.size() / 2, size_t{16}, size_t{4}}) {
    SCOPED_TRACE(keep);
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(keep));
    expectRefused(loadGltf(write("cut.glb", cut)), "cut.glb");
  }
}

TEST_F(GltfBadInput, WrongGlbMagic) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  std::vector<uint8_t> bytes = b.glb(oneMeshScene(primitive(pos)));
  bytes[3] = 'X';
  expectRefused(loadGltf(write("magic.glb", bytes)), "magic.glb", "magic");
}

// ---------------------------------------------------------------- sample models

class GltfSampleModels : public ::testing::Test {
 protected:
  void SetUp() override {
    assets_ = fs::path(TESSERA_SHARED_DIR) / "assets";
    if (!fs::is_directory(assets_))
      GTEST_SKIP() << "sample models not found at " << assets_ << " (no ../shared checkout)";
  }

  LoadedScene load(const std::string& relative) const {
    Expected<LoadedScene> result = loadGltf(assets_ / relative);
    EXPECT_TRUE(result.ok()) << (result.ok() ? "" : result.error().message);
    if (!result.ok()) return {};
    EXPECT_GT(result->scene.triangleCount(), 0u) << relative;
    return std::move(result).value();
  }

  static size_t countLights(const Scene& scene, LightType type) {
    size_t n = 0;
    for (const Light& light : scene.lights) n += light.type == type;
    return n;
  }

  fs::path assets_;
};

TEST_F(GltfSampleModels, DamagedHelmetGlbLoads) {
  const LoadedScene loaded = load("DamagedHelmet/DamagedHelmet.glb");
  EXPECT_GT(loaded.scene.triangleCount(), 10000u);
}

TEST_F(GltfSampleModels, DuckLoadsWithItsCamera) {
  const LoadedScene loaded = load("Duck/Duck.gltf");
  ASSERT_TRUE(loaded.scene.camera.has_value());
  EXPECT_EQ(loaded.scene.camera->projection, ProjectionType::Perspective);
}

// Suzanne's counts and extent, read from its JSON independently of the
// loader: every primitive's triangles (index count / 3) and its POSITION
// accessor's min and max, which the loaded mesh must reproduce.
TEST_F(GltfSampleModels, SuzanneHasTheFilesTrianglesExtentAndTextures) {
  std::ifstream in(assets_ / "Suzanne/Suzanne.gltf");
  const nlohmann::json j = nlohmann::json::parse(in);
  size_t triangles = 0;
  Vec3 lo(kInfinity), hi(-kInfinity);
  for (const auto& mesh : j["meshes"]) {
    for (const auto& primitive : mesh["primitives"]) {
      triangles += j["accessors"][primitive["indices"].get<size_t>()]["count"].get<size_t>() / 3;
      const auto& position = j["accessors"][primitive["attributes"]["POSITION"].get<size_t>()];
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], position["min"][k].get<float>());
        hi[k] = std::max(hi[k], position["max"][k].get<float>());
      }
    }
  }
  const LoadedScene loaded = load("Suzanne/Suzanne.gltf");
  const Scene& scene = loaded.scene;
  EXPECT_EQ(scene.triangleCount(), triangles);
  ASSERT_EQ(scene.meshes.size(), 1u);
  Vec3 got_lo(kInfinity), got_hi(-kInfinity);
  for (const Vec3& p : scene.meshes[0].positions) {
    got_lo = glm::min(got_lo, p);
    got_hi = glm::max(got_hi, p);
  }
  expectVec3Near(got_lo, lo, 1e-6f);
  expectVec3Near(got_hi, hi, 1e-6f);
  // Its material samples a base colour and a metallic-roughness texture.
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_TRUE(scene.materials[0].base_color_texture.valid());
  EXPECT_TRUE(scene.materials[0].metallic_roughness_texture.valid());
  EXPECT_EQ(scene.meshes[0].texcoords.size(), scene.meshes[0].positions.size());
}

TEST_F(GltfSampleModels, CamerasLoadsItsFirstCamera) {
  // Nodes 1 (perspective) and 2 (orthographic) both carry cameras.
  const LoadedScene loaded = load("Cameras/Cameras.gltf");
  ASSERT_TRUE(loaded.scene.camera.has_value());
  const Camera& camera = *loaded.scene.camera;
  EXPECT_EQ(camera.projection, ProjectionType::Perspective);
  EXPECT_NEAR(camera.yfov, 0.7f, 1e-6f);
  expectVec3Near(camera.eye(), {0.5f, 0.5f, 3.0f});
}

TEST_F(GltfSampleModels, LightsPunctualLampHasFivePointLights) {
  const LoadedScene loaded = load("LightsPunctualLamp/LightsPunctualLamp.gltf");
  EXPECT_EQ(loaded.scene.lights.size(), 5u);
  EXPECT_EQ(countLights(loaded.scene, LightType::Point), 5u);
}

TEST_F(GltfSampleModels, GdxSpotLightTestHasOneSpotLight) {
  const LoadedScene loaded = load("GdxSpotLightTest/spotLightTest.gltf");
  ASSERT_EQ(loaded.scene.lights.size(), 1u);
  const Light& spot = loaded.scene.lights[0];
  EXPECT_EQ(spot.type, LightType::Spot);
  EXPECT_NEAR(spot.inner_cone, 0.1452684663f, 1e-6f);
  EXPECT_NEAR(spot.outer_cone, 0.1998402178f, 1e-6f);
  // The light sits at its parent node's translation.
  expectVec3Near(spot.position, {1.4642665f, 3.7217090f, -1.5675578f});
  EXPECT_NEAR(glm::length(spot.direction), 1.0f, 1e-5f);
}

// --- limits and the path policy (core/path_policy.h, core/resource_budget.h) ---

class GltfLimits : public GltfLoader {};

TEST_F(GltfLimits, PathPolicyKeepsUrisInsideTheSceneFolder) {
  fs::create_directories(dir_ / "scene" / "sub");
  fs::create_directories(dir_ / "other");
  std::ofstream(dir_ / "scene" / "sub" / "a.bin") << "x";
  std::ofstream(dir_ / "other" / "b.bin") << "x";
  const PathPolicy policy(dir_ / "scene", {});
  EXPECT_TRUE(policy.resolve("sub/a.bin").ok());
  EXPECT_TRUE(policy.resolve("sub/../sub/a.bin").ok());
  for (const char* uri : {"../other/b.bin", "/etc/passwd", "file:///etc/passwd",
                          "http://example.com/a.bin", "", "sub/../../other/b.bin"}) {
    const Expected<fs::path> r = policy.resolve(uri);
    EXPECT_FALSE(r.ok()) << uri;
    if (!r.ok()) {
      EXPECT_EQ(r.error().kind, ErrorKind::Scene);
    }
  }
  // A folder allowed by the caller, and nothing outside it.
  const PathPolicy wider(dir_ / "scene", {dir_ / "other"});
  EXPECT_TRUE(wider.resolve("../other/b.bin").ok());
  EXPECT_FALSE(wider.resolve("../../etc/passwd").ok());
  // A folder whose name merely starts like an allowed one is not inside it.
  fs::create_directories(dir_ / "scene2");
  std::ofstream(dir_ / "scene2" / "c.bin") << "x";
  EXPECT_FALSE(policy.resolve("../scene2/c.bin").ok());
}

TEST_F(GltfLimits, AllowedPathsLetABufferOutsideTheFolderIn) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  fs::create_directories(dir_ / "scene");
  fs::create_directories(dir_ / "data");
  std::ofstream(dir_ / "data" / "t.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(b.bin().data()),
             static_cast<std::streamsize>(b.bin().size()));
  const fs::path scene = write("scene/t.gltf", b.json(oneMeshScene(primitive(pos)), "../data/t.bin"));
  expectRefused(loadGltf(scene), "t.gltf", "outside the scene's folder");
  LoadOptions options;
  options.allowed_paths = {dir_ / "data"};
  const Expected<LoadedScene> loaded = loadGltf(scene, options);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->scene.meshes.size(), 1u);
}

TEST_F(GltfLimits, FromMemoryMatchesFromFile) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const std::string json = b.json(oneMeshScene(primitive(pos)));
  const Expected<LoadedScene> loaded = loadGltfFromMemory(
      reinterpret_cast<const unsigned char*>(json.data()), json.size(), "mem.gltf", dir_);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->scene.meshes.size(), 1u);
  EXPECT_EQ(loaded->scene.meshes[0].positions.size(), 3u);
  const std::vector<uint8_t> glb = b.glb(oneMeshScene(primitive(pos)));
  EXPECT_TRUE(loadGltfFromMemory(glb.data(), glb.size(), "mem.glb", dir_).ok());
}

TEST_F(GltfLimits, FileOverTheLimitsIsAResourceError) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  const fs::path scene = write("big.gltf", b.json(oneMeshScene(primitive(pos))));
  LoadOptions small_file;
  small_file.max_file_bytes = 64;
  Expected<LoadedScene> r = loadGltf(scene, small_file);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::Resource) << r.error().message;
  EXPECT_NE(r.error().message.find("big.gltf"), std::string::npos);
  LoadOptions small_budget;
  small_budget.memory_budget = 4096;  // the JSON alone needs kJsonBytesFactor x its size
  r = loadGltf(scene, small_budget);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::Resource) << r.error().message;
}

TEST_F(GltfLimits, EveryAccessorIsBoundsCheckedEvenWhenUnused) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  b.addAccessorJson(R"({"bufferView":0,"componentType":5126,"count":99,"type":"VEC3"})");
  expectRefused(loadGltf(write("unused.gltf", b.json(oneMeshScene(primitive(pos))))), "unused.gltf",
                "accessors[1]");
}

TEST_F(GltfLimits, VersionOtherThanTwoIsRefused) {
  GltfBuilder b;
  const int pos = b.addVec3(kTriangle);
  std::string json = b.json(oneMeshScene(primitive(pos)));
  json.replace(json.find("\"2.0\""), 5, "\"1.0\"");
  expectRefused(loadGltf(write("v1.gltf", json)), "v1.gltf", "asset.version");
}

// The estimate bounds what a real frame allocates, counted from the frame's
// own planes (every G-buffer plane, the Gouraud colours, each variant's four
// image planes), and is not wildly above it; the check refuses exactly past
// the estimate and names the file.
// With vertex colours the G-buffer has its per-pixel coefficient planes,
// without them its material table.
TEST(ResourceBudget, FrameFootprintBoundsTheFramesPlanes) {
  for (bool coloured : {false, true}) {
  SCOPED_TRACE(coloured ? "vertex colours" : "no vertex colours");
  Scene scene;
  scene.materials.push_back(phongMaterial(Vec3(0.5f), Vec3(0.5f), 8.0f));
  Mesh tri;
  tri.positions = {{-1, -1, -3}, {1, -1, -3}, {0, 1, -3}};
  tri.normals.assign(3, Vec3(0, 0, 1));
  tri.indices = {0, 1, 2};
  if (coloured) tri.colors.assign(3, Vec4(1.0f, 0.5f, 0.5f, 1.0f));
  scene.meshes.push_back(tri);
  scene.instances.push_back({0, Mat4(1.0f)});
  RenderSettings settings;
  settings.width = 120;
  settings.height = 70;
  settings.variants = {ShadingVariant::Phong, ShadingVariant::Gouraud, ShadingVariant::Toon};
  Expected<Frame> frame = render(scene, settings);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  const GBuffer& gb = frame->gbuffer;
  ASSERT_EQ(gb.hasPerPixelCoefficients(), coloured);
  uint64_t bytes = 0;
  auto add = [&](const auto& plane) { bytes += plane.size() * sizeof(plane[0]); };
  for (const Plane3* p3 : {&gb.position, &gb.normal, &gb.ka, &gb.kd, &gb.ks, &gb.ke, &gb.gouraud}) {
    add(p3->x);
    add(p3->y);
    add(p3->z);
  }
  add(gb.depth);
  add(gb.visibility);
  add(gb.view_depth);
  add(gb.material);
  add(gb.shininess);
  for (const VariantImage& vi : frame->images) {
    add(vi.image.r);
    add(vi.image.g);
    add(vi.image.b);
    add(vi.image.a);
  }
  ASSERT_GT(bytes, 0u);
  FrameSize size;
  size.width = 120;
  size.height = 70;
  size.variants = 3;
  size.gouraud = true;
  size.per_pixel_coefficients = coloured;
  const FrameFootprint f = estimateFrame(size);
  EXPECT_GE(f.pixels, bytes);
  EXPECT_LE(f.pixels, bytes + bytes / 2) << "the estimate should stay near the real planes";
  EXPECT_TRUE(checkFrameBudget(size, f.total(), "x").ok());
  const Status over = checkFrameBudget(size, f.total() - 1, "scene.gltf");
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().kind, ErrorKind::Resource);
  EXPECT_NE(over.error().message.find("scene.gltf"), std::string::npos);
  EXPECT_NE(over.error().message.find("memory budget"), std::string::npos);
  }
}

TEST(ResourceBudget, TrianglesAndLightsCountAndNothingOverflows) {
  FrameSize size;
  size.width = size.height = 1;
  size.triangles = uint64_t{1} << 62;
  size.lights = uint64_t{1} << 62;
  EXPECT_FALSE(checkFrameBudget(size, uint64_t{1} << 40, "x").ok());
  FrameSize lights;
  lights.width = lights.height = 1;
  lights.lights = 1000000;
  EXPECT_FALSE(checkFrameBudget(lights, uint64_t{16} << 20, "x").ok());
  EXPECT_GT(defaultMemoryBudget(), 0u);
}

}  // namespace
}  // namespace tessera
