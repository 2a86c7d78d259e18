// Bad input through the command line, as a render farm would meet it: every
// row of the robustness table ends in the right exit code, one line on stderr
// naming the file, and no output file (nor temporary file) left behind; the
// valid edge cases render instead.
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <OpenEXR/ImfRgbaFile.h>
#include <OpenEXR/ImfArray.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base64.h"
#include "reference/exr_planes.h"
#include "reference/reference_renderer.h"
#include <tessera/gltf.h>

namespace fs = std::filesystem;
using nlohmann::json;
using tessera::base64;

namespace {

#ifndef TESSERA_CLI_PATH
#define TESSERA_CLI_PATH ""
#endif

// Written in place of a number, then replaced in the JSON text: JSON has no
// NaN or Inf, but 1e999 parses to +Inf and a bare NaN is what a careless
// exporter writes.
constexpr double kInfMarker = 123456.5;
constexpr double kNanMarker = 654321.5;

template <class T>
void append(std::vector<uint8_t>& bytes, T value) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes.insert(bytes.end(), raw, raw + sizeof(T));
}

// A small valid scene, to be broken one field at a time: a quad facing +Z
// (two triangles, positions, normals, 16-bit indices in one buffer), a
// camera at z = 3 looking at it, one point light.
struct SceneSpec {
  std::vector<float> positions = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
  bool camera = true;
  bool light = true;
  bool mesh = true;
  std::string buffer_uri;  // empty: a data URI

  std::vector<uint8_t> bin() const {
    std::vector<uint8_t> b;
    for (float v : positions) append(b, v);
    for (float v : normals) append(b, v);
    for (uint16_t i : indices) append(b, i);
    while (b.size() % 4 != 0) b.push_back(0);
    return b;
  }

  json document() const {
    const std::vector<uint8_t> bytes = bin();
    json j;
    j["asset"] = {{"version", "2.0"}};
    j["buffers"] = json::array({{{"byteLength", bytes.size()}}});
    j["buffers"][0]["uri"] = buffer_uri.empty()
                                 ? "data:application/octet-stream;base64," + base64(bytes)
                                 : buffer_uri;
    const size_t pos_bytes = positions.size() * 4, nrm_bytes = normals.size() * 4;
    j["bufferViews"] = json::array({
        {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", pos_bytes}},
        {{"buffer", 0}, {"byteOffset", pos_bytes}, {"byteLength", nrm_bytes}},
        {{"buffer", 0}, {"byteOffset", pos_bytes + nrm_bytes}, {"byteLength", indices.size() * 2}},
    });
    j["accessors"] = json::array({
        {{"bufferView", 0}, {"componentType", 5126}, {"count", positions.size() / 3},
         {"type", "VEC3"}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", normals.size() / 3},
         {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5123}, {"count", indices.size()},
         {"type", "SCALAR"}},
    });
    j["meshes"] = json::array({{{"primitives", json::array({{
                                   {"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                                   {"indices", 2},
                                   {"material", 0},
                               }})}}});
    j["materials"] = json::array({{{"pbrMetallicRoughness",
                                    {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}},
                                     {"metallicFactor", 0.0}}}}});
    j["nodes"] = json::array();
    j["scenes"] = json::array({{{"nodes", json::array()}}});
    j["scene"] = 0;
    auto addRoot = [&](json node) {
      j["scenes"][0]["nodes"].push_back(j["nodes"].size());
      j["nodes"].push_back(std::move(node));
    };
    if (mesh) addRoot({{"mesh", 0}});
    if (camera) {
      j["cameras"] = json::array(
          {{{"type", "perspective"},
            {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100.0}, {"aspectRatio", 1.0}}}}});
      addRoot({{"camera", 0}, {"translation", {0.0, 0.0, 3.0}}});
    }
    if (light) {
      j["extensionsUsed"] = json::array({"KHR_lights_punctual"});
      j["extensions"]["KHR_lights_punctual"]["lights"] = json::array(
          {{{"type", "point"}, {"color", {1.0, 1.0, 1.0}}, {"intensity", 20.0}, {"range", 50.0}}});
      addRoot({{"translation", {0.0, 0.0, 2.0}},
               {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    }
    return j;
  }
};

std::string text(const json& j) {
  std::string s = j.dump();
  auto replace = [&](const std::string& from, const std::string& to) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
      s.replace(p, from.size(), to);
  };
  replace(json(kInfMarker).dump(), "1e999");
  replace(json(kNanMarker).dump(), "NaN");
  return s;
}

std::vector<uint8_t> glb(const json& j, const std::vector<uint8_t>& bin) {
  std::string t = j.dump();
  while (t.size() % 4 != 0) t += ' ';
  std::vector<uint8_t> out = {'g', 'l', 'T', 'F'};
  append(out, uint32_t{2});
  append(out, static_cast<uint32_t>(12 + 8 + t.size() + 8 + bin.size()));
  append(out, static_cast<uint32_t>(t.size()));
  append(out, uint32_t{0x4E4F534A});  // "JSON"
  out.insert(out.end(), t.begin(), t.end());
  append(out, static_cast<uint32_t>(bin.size()));
  append(out, uint32_t{0x004E4942});  // "BIN\0"
  out.insert(out.end(), bin.begin(), bin.end());
  return out;
}

// The same document as a .glb with its buffer in the BIN chunk.
std::vector<uint8_t> glbOf(const SceneSpec& spec) {
  json j = spec.document();
  j["buffers"][0].erase("uri");
  return glb(j, spec.bin());
}

struct CliRun {
  int code;
  std::string out, err;
};

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(TESSERA_CLI_PATH).empty()) GTEST_SKIP() << "the CLI is not built";
    std::random_device rd;
    root_ = fs::temp_directory_path() / ("tessera-bad-" + std::to_string(rd()));
    scenes_ = root_ / "scenes";
    out_ = root_ / "out";
    fs::create_directories(scenes_);
    fs::create_directories(out_);
  }
  void TearDown() override {
    if (!root_.empty()) fs::remove_all(root_);
  }

  fs::path write(const std::string& name, const std::string& content) const {
    const fs::path p = scenes_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  fs::path write(const std::string& name, const std::vector<uint8_t>& bytes) const {
    return write(name, std::string(bytes.begin(), bytes.end()));
  }
  fs::path write(const std::string& name, const json& j) const { return write(name, text(j)); }

  CliRun run(const std::string& args) const {
    const fs::path out = root_ / "stdout.txt", err = root_ / "stderr.txt";
    const std::string cmd = std::string("'") + TESSERA_CLI_PATH + "' " + args + " >'" +
                            out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    CliRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  // Renders `scene` small into out/, with an EXR, a PNG and stats.
  CliRun render(const fs::path& scene, const std::string& extra = "") const {
    return run("render '" + scene.string() + "' -o '" + (out_ / "o.exr").string() + "' --png '" +
               (out_ / "o.png").string() + "' --stats '" + (out_ / "s.json").string() +
               "' --width 32 --height 32 --threads 2 " + extra);
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  size_t outputCount() const {
    return size_t(std::distance(fs::directory_iterator(out_), fs::directory_iterator()));
  }

  // The failure contract: exit code, one line "tessera: ..." naming the
  // file and the problem, and out/ still empty.
  void expectRefused(const CliRun& r, int code, const std::string& file,
                     const std::string& fragment) const {
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    EXPECT_EQ(r.err.rfind("tessera: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << "want the file " << file << " in " << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos)
        << "want \"" << fragment << "\" in " << r.err;
    EXPECT_EQ(outputCount(), 0u) << "an output (or temporary) file was left behind";
  }

  void expectSceneRefused(const std::string& name, const json& doc, const std::string& fragment) {
    SCOPED_TRACE(name);
    expectRefused(render(write(name, doc)), 3, name, fragment);
  }

  fs::path root_, scenes_, out_;
};

// --- files that are not glTF ------------------------------------------------

TEST_F(BadInput, NotJsonIsASceneError) {
  expectRefused(render(write("garbage.gltf", std::string("this is { not json"))), 3,
                "garbage.gltf", "");
}

TEST_F(BadInput, JsonButNotGltfIsASceneError) {
  expectRefused(render(write("other.gltf", std::string(R"({"hello":"world"})"))), 3,
                "other.gltf", "asset");
}

TEST_F(BadInput, EmptyFileIsASceneError) {
  expectRefused(render(write("empty.gltf", std::string())), 3, "empty.gltf", "empty");
}

TEST_F(BadInput, TruncatedGlbIsASceneError) {
  const std::vector<uint8_t> whole = glbOf(SceneSpec());
  for (size_t keep : {size_t{2}, size_t{12}, size_t{30}, whole.size() - 5}) {
    SCOPED_TRACE(keep);
    const std::vector<uint8_t> cut(whole.begin(), whole.begin() + static_cast<long>(keep));
    expectRefused(render(write("cut.glb", cut)), 3, "cut.glb", "truncated");
  }
}

TEST_F(BadInput, WrongGlbMagicIsASceneError) {
  std::vector<uint8_t> bytes = glbOf(SceneSpec());
  bytes[0] = 'g';
  bytes[1] = 'L';
  expectRefused(render(write("magic.glb", bytes)), 3, "magic.glb", "magic");
}

TEST_F(BadInput, WrongGlbLengthIsASceneError) {
  std::vector<uint8_t> bytes = glbOf(SceneSpec());
  const uint32_t too_long = static_cast<uint32_t>(bytes.size() + 64);
  std::memcpy(bytes.data() + 8, &too_long, 4);
  expectRefused(render(write("long.glb", bytes)), 3, "long.glb", "header says");
  const uint32_t too_short = 24;  // shorter than its own JSON chunk
  std::memcpy(bytes.data() + 8, &too_short, 4);
  expectRefused(render(write("short.glb", bytes)), 3, "short.glb", "length");
}

TEST_F(BadInput, GltfVersionOtherThanTwoIsASceneError) {
  for (const char* version : {"1.0", "3.0", "2", "two"}) {
    SCOPED_TRACE(version);
    json doc = SceneSpec().document();
    doc["asset"]["version"] = version;
    expectSceneRefused("version.gltf", doc, "asset.version");
  }
  json doc = SceneSpec().document();
  doc["asset"]["minVersion"] = "2.1";
  expectSceneRefused("min.gltf", doc, "asset.minVersion");
}

// --- buffers and accessors --------------------------------------------------

TEST_F(BadInput, BufferShorterThanDeclaredIsASceneError) {
  json doc = SceneSpec().document();
  doc["buffers"][0]["byteLength"] = 4096;  // the data URI holds far fewer
  expectSceneRefused("short_data.gltf", doc, "");

  SceneSpec external;
  external.buffer_uri = "short.bin";
  const std::vector<uint8_t> bin = external.bin();
  write("short.bin", std::vector<uint8_t>(bin.begin(), bin.begin() + 16));
  expectSceneRefused("short_file.gltf", external.document(), "short.bin");
}

TEST_F(BadInput, AccessorPastItsBufferIsASceneError) {
  json doc = SceneSpec().document();
  doc["accessors"][0]["count"] = 1000;
  expectSceneRefused("past.gltf", doc, "accessors[0]");
  doc = SceneSpec().document();
  doc["bufferViews"][2]["byteLength"] = 100000;
  expectSceneRefused("view.gltf", doc, "bufferViews[2]");
}

TEST_F(BadInput, IndexValuePastTheVertexCountIsASceneError) {
  SceneSpec spec;
  spec.indices = {0, 1, 2, 0, 2, 40};
  expectSceneRefused("index.gltf", spec.document(), "meshes[0].primitives[0].indices");
}

TEST_F(BadInput, IndicesOfEveryKindOutOfRangeAreSceneErrors) {
  struct Case {
    const char* name;
    json::json_pointer field;
    json value;
    const char* fragment;
  };
  const Case cases[] = {
      {"node", json::json_pointer("/scenes/0/nodes/0"), 9, "scenes[0].nodes[0]"},
      {"mesh", json::json_pointer("/nodes/0/mesh"), 4, "nodes[0].mesh"},
      {"accessor", json::json_pointer("/meshes/0/primitives/0/attributes/NORMAL"), 7,
       "attributes.NORMAL"},
      {"bufferView", json::json_pointer("/accessors/1/bufferView"), 5, "accessors[1].bufferView"},
      {"buffer", json::json_pointer("/bufferViews/1/buffer"), 3, "bufferViews[1].buffer"},
      {"material", json::json_pointer("/meshes/0/primitives/0/material"), 2,
       "primitives[0].material"},
      {"camera", json::json_pointer("/nodes/1/camera"), 6, "nodes[1].camera"},
      {"light", json::json_pointer("/nodes/2/extensions/KHR_lights_punctual/light"), 3,
       "KHR_lights_punctual.light"},
      {"texture", json::json_pointer("/materials/0/pbrMetallicRoughness/baseColorTexture"),
       json{{"index", 4}}, "baseColorTexture.index"},
      {"negative", json::json_pointer("/nodes/0/mesh"), -3, "nodes[0].mesh"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    json doc = SceneSpec().document();
    doc[c.field] = c.value;
    expectSceneRefused(std::string("ref_") + c.name + ".gltf", doc, c.fragment);
  }
  // A texture whose image or sampler does not exist.
  json doc = SceneSpec().document();
  doc["textures"] = json::array({{{"source", 3}}});
  expectSceneRefused("ref_image.gltf", doc, "textures[0].source");
  doc["textures"] = json::array({{{"sampler", 2}}});
  expectSceneRefused("ref_sampler.gltf", doc, "textures[0].sampler");
}

TEST_F(BadInput, NodeThatIsItsOwnAncestorIsASceneError) {
  json doc = SceneSpec().document();
  doc["nodes"][0]["children"] = json::array({0});
  expectSceneRefused("self.gltf", doc, "own ancestor");
  doc = SceneSpec().document();
  doc["nodes"].push_back({{"children", json::array({4})}});  // 3 -> 4 -> 3
  doc["nodes"].push_back({{"children", json::array({3})}});
  expectSceneRefused("cycle.gltf", doc, "own ancestor");
}

// --- numbers that are not finite --------------------------------------------

TEST_F(BadInput, NanAndInfInPositionsAndNormalsAreSceneErrors) {
  for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
    SCOPED_TRACE(bad);
    SceneSpec spec;
    spec.positions[4] = bad;
    expectSceneRefused("pos.gltf", spec.document(), "attributes.POSITION");
    spec = SceneSpec();
    spec.normals[2] = bad;
    expectSceneRefused("nrm.gltf", spec.document(), "attributes.NORMAL");
  }
}

// JSON has no NaN or Inf: a bare NaN is a syntax error and 1e999 overflows
// the parser, so both are refused before validation. A finite double past
// the float range (1e39) becomes Inf on conversion: validation refuses it,
// naming the field.
constexpr double kPastFloat = 1e39;

TEST_F(BadInput, NanAndInfInLightsAreSceneErrors) {
  const std::string light = "/extensions/KHR_lights_punctual/lights/0";
  struct Case {
    std::string field;
    const char* path;
  };
  const Case cases[] = {{light + "/color/1", "lights[0].color"},
                        {light + "/range", "lights[0].range"},
                        {light + "/intensity", "lights[0].intensity"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    for (double marker : {kInfMarker, kNanMarker}) {
      json doc = SceneSpec().document();
      doc[json::json_pointer(c.field)] = marker;
      expectSceneRefused("light_json.gltf", doc, "");
    }
    json doc = SceneSpec().document();
    doc[json::json_pointer(c.field)] = kPastFloat;
    expectSceneRefused("light.gltf", doc, c.path);
  }
}

TEST_F(BadInput, NegativeLightRangeIsASceneError) {
  json doc = SceneSpec().document();
  doc["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = -2.0;
  expectSceneRefused("negrange.gltf", doc, "lights[0].range");
}

TEST_F(BadInput, NanAndInfInTheCameraAreSceneErrors) {
  for (const char* field : {"yfov", "znear", "zfar", "aspectRatio"}) {
    SCOPED_TRACE(field);
    json doc = SceneSpec().document();
    for (double marker : {kInfMarker, kNanMarker}) {
      doc["cameras"][0]["perspective"][field] = marker;
      expectSceneRefused("cam_json.gltf", doc, "");
    }
    doc["cameras"][0]["perspective"][field] = kPastFloat;
    expectSceneRefused("cam.gltf", doc, std::string("cameras[0].perspective.") + field);
  }
  json doc = SceneSpec().document();
  doc["nodes"][1]["translation"] = {0.0, kPastFloat, 3.0};
  expectSceneRefused("cam_node.gltf", doc, "nodes[1]");
  doc["nodes"][1]["translation"] = {0.0, kNanMarker, 3.0};
  expectSceneRefused("cam_node_nan.gltf", doc, "");
}

// --- the command line -------------------------------------------------------

TEST_F(BadInput, ImageSizeZeroNegativeOrAbsurdIsAUsageError) {
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  for (const char* size : {"--width 0", "--width -4", "--height 0", "--height -1",
                           "--width 100000", "--height 16385", "--width 1e9", "--width 99999999999"}) {
    SCOPED_TRACE(size);
    expectRefused(run("render '" + scene.string() + "' -o '" + (out_ / "o.exr").string() + "' " +
                      size),
                  2, "", size[2] == 'w' ? "width" : "height");
  }
}

TEST_F(BadInput, UnknownOptionsAreUsageErrors) {
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  for (const char* option : {"--frobnicate", "-x", "--allow-path", "--memory-budget 0",
                             "--memory-budget lots", "--allow-path /no/such/folder"}) {
    SCOPED_TRACE(option);
    expectRefused(run("render '" + scene.string() + "' -o '" + (out_ / "o.exr").string() + "' " +
                      option),
                  2, "", "");
  }
}

// --- outputs that cannot be written -----------------------------------------

TEST_F(BadInput, OutputInAMissingFolderIsAnOutputError) {
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  const fs::path target = out_ / "missing" / "o.exr";
  expectRefused(run("render '" + scene.string() + "' -o '" + target.string() + "'"), 4,
                target.string(), "");
}

TEST_F(BadInput, OutputInAFolderThatCannotHoldFilesIsAnOutputError) {
  // Tests run as root, for whom chmod does not stop a write: a "folder" that
  // is a regular file, and /proc, refuse new files to anyone.
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  std::ofstream(out_ / "plain") << "x";
  for (const fs::path& target : {out_ / "plain" / "o.exr", fs::path("/proc/tessera-o.exr")}) {
    SCOPED_TRACE(target);
    const CliRun r = run("render '" + scene.string() + "' -o '" + target.string() + "'");
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find(target.string()), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_FALSE(fs::exists(target));
  }
  EXPECT_EQ(outputCount(), 1u);  // just "plain"
}

TEST_F(BadInput, FullDeviceIsAnOutputErrorAndLeavesNothing) {
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  // /dev/full as the stats file, and behind a link named like the EXR.
  fs::create_symlink("/dev/full", out_ / "full.exr");
  CliRun r = run("render '" + scene.string() + "' -o '" + (out_ / "full.exr").string() +
                 "' --width 16 --height 16 --quiet");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("full.exr"), std::string::npos) << r.err;
  fs::remove(out_ / "full.exr");
  r = run("render '" + scene.string() + "' -o '" + (out_ / "o.exr").string() +
          "' --stats /dev/full --width 16 --height 16 --quiet");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  EXPECT_EQ(outputCount(), 0u);
}

TEST_F(BadInput, FullDiskIsAnOutputErrorAndKeepsTheOldFile) {
  const fs::path disk = root_ / "tiny";
  fs::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=48k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  const fs::path target = disk / "o.exr";
  std::ofstream(target) << "old";
  // Noise-free but large enough: 512x512 RGBA float EXR does not fit 48 KiB.
  const CliRun r = run("render '" + scene.string() + "' -o '" + target.string() +
                       "' --width 512 --height 512 --aov z,normal,position --quiet");
  const std::string old = slurp(target);
  const size_t files =
      size_t(std::distance(fs::directory_iterator(disk), fs::directory_iterator()));
  ::umount(disk.c_str());
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find(target.string()), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_EQ(old, "old");
  EXPECT_EQ(files, 1u) << "a temporary file was left on the full disk";
}

// --- URIs that reach outside the scene's folder -----------------------------

TEST_F(BadInput, BufferUrisOutsideTheSceneFolderAreRefused) {
  struct Case {
    const char* uri;
    const char* fragment;
  };
  const Case cases[] = {
      {"../../etc/passwd", "outside the scene's folder"},
      {"/etc/passwd", "absolute path"},
      {"file:///etc/passwd", "scheme"},
      {"%2e%2e/%2e%2e/etc/passwd", "outside the scene's folder"},
      {"sub/../../out/x.bin", "outside the scene's folder"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.uri);
    SceneSpec spec;
    spec.buffer_uri = c.uri;
    expectSceneRefused("uri.gltf", spec.document(), c.fragment);
  }
}

TEST_F(BadInput, ImageUrisOutsideTheSceneFolderAreRefused) {
  for (const char* uri : {"../../etc/passwd", "/etc/passwd", "file:///etc/passwd"}) {
    SCOPED_TRACE(uri);
    json doc = SceneSpec().document();
    doc["images"] = json::array({{{"uri", uri}}});
    doc["textures"] = json::array({{{"source", 0}}});
    expectSceneRefused("image.gltf", doc, uri);
  }
}

TEST_F(BadInput, SymbolicLinkOutOfTheFolderIsRefused) {
  SceneSpec spec;
  const std::vector<uint8_t> bin = spec.bin();
  const fs::path outside = root_ / "outside.bin";
  std::ofstream(outside, std::ios::binary).write(reinterpret_cast<const char*>(bin.data()),
                                                 static_cast<std::streamsize>(bin.size()));
  fs::create_symlink(outside, scenes_ / "link.bin");
  spec.buffer_uri = "link.bin";
  expectSceneRefused("link.gltf", spec.document(), "outside the scene's folder");

  // --allow-path lets that folder in; then it renders.
  const CliRun r = render(scenes_ / "link.gltf", "--quiet --allow-path '" + root_.string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out_ / "o.exr"));
}

TEST_F(BadInput, BuffersInTheSceneFolderAndBelowLoad) {
  SceneSpec spec;
  const std::vector<uint8_t> bin = spec.bin();
  fs::create_directories(scenes_ / "data");
  std::ofstream(scenes_ / "data" / "q.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  spec.buffer_uri = "data/../data/q.bin";
  const CliRun r = render(write("below.gltf", spec.document()), "--quiet");
  EXPECT_EQ(r.code, 0) << r.err;
}

// --- resource limits --------------------------------------------------------

TEST_F(BadInput, FrameOverTheMemoryBudgetIsAResourceError) {
  const fs::path scene = write("ok.gltf", SceneSpec().document());
  const CliRun r = run("render '" + scene.string() + "' -o '" + (out_ / "o.exr").string() +
                       "' --width 16384 --height 16384 --memory-budget 256");
  expectRefused(r, 5, "ok.gltf", "memory budget");
}

TEST_F(BadInput, SceneFileOverTheMemoryBudgetIsAResourceError) {
  SceneSpec spec;
  json doc = spec.document();
  doc["extras"] = {{"padding", std::string(size_t{1} << 20, 'x')}};  // 1 MiB of JSON
  expectRefused(render(write("big.gltf", doc), "--memory-budget 4"), 5, "big.gltf", "budget");
}

TEST_F(BadInput, ImageOverThePixelLimitIsAResourceError) {
  // A PNG header (signature + IHDR) claiming 100000 x 100000 pixels.
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13,
                              'I',  'H', 'D', 'R'};
  for (uint32_t side : {100000u, 100000u}) {
    for (int shift : {24, 16, 8, 0}) png.push_back(static_cast<uint8_t>(side >> shift));
  }
  png.insert(png.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0});
  json doc = SceneSpec().document();
  doc["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png)}}});
  doc["textures"] = json::array({{{"source", 0}}});
  expectRefused(render(write("huge_image.gltf", doc)), 5, "huge_image.gltf", "images[0]");
}

// --- valid edge cases render ------------------------------------------------

json stats(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// Mean alpha and the RGB of the centre pixel of an EXR.
struct ExrSummary {
  double coverage = 0;
  float r = 0, g = 0, b = 0;
};
ExrSummary summarize(const fs::path& p) {
  Imf::RgbaInputFile in(p.c_str());
  const Imath::Box2i dw = in.dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  Imf::Array2D<Imf::Rgba> px(h, w);
  in.setFrameBuffer(&px[0][0] - dw.min.x - dw.min.y * w, 1, static_cast<size_t>(w));
  in.readPixels(dw.min.y, dw.max.y);
  ExrSummary s;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) s.coverage += px[y][x].a;
  s.coverage /= double(w) * h;
  const Imf::Rgba c = px[h / 2][w / 2];
  s.r = c.r;
  s.g = c.g;
  s.b = c.b;
  return s;
}

TEST_F(BadInput, NoMeshesRendersAnEmptyImageWithAWarning) {
  SceneSpec spec;
  spec.mesh = false;
  const CliRun r = render(write("nomesh.gltf", spec.document()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("no meshes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nomesh.gltf"), std::string::npos) << r.err;
  EXPECT_EQ(stats(out_ / "s.json")["triangles_in"], 0);
  EXPECT_EQ(summarize(out_ / "o.exr").coverage, 0.0);
}

// A scene with no lights and no ambient gets the default rig: the image is
// the reference renderer's with the rig built from its definition (ambient
// 0.1, a white distant light along normalize(f - 0.5 u + 0.25 r)), at every
// pixel, and differs from the rig's ambient alone. Was satisfied by any
// red above zero, which the rig's ambient alone gives.
TEST_F(BadInput, NoLightsUsesTheDefaultRigWithAWarning) {
  SceneSpec spec;
  spec.light = false;
  const fs::path file = write("nolight.gltf", spec.document());
  const CliRun r = render(file);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("default light rig"), std::string::npos) << r.err;
  tessera::Expected<tessera::LoadedScene> loaded = tessera::loadGltf(file);
  ASSERT_TRUE(loaded.ok());
  reference::RefSettings s;
  s.width = s.height = 32;
  const reference::RefFrame ref = reference::renderReference(loaded->scene, s);
  const reference::ExrPlanes exr = reference::readExr(out_ / "o.exr", {"R", "G", "B", "A"});
  size_t compared = 0, beyond_ambient = 0;
  for (size_t i = 0; i < ref.px.size(); ++i) {
    const reference::RefPixel& p = ref.px[i];
    if (p.ambiguous || !p.covered) continue;
    ++compared;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      const double want = ref.images[0].rgb[i][c];
      // tests/reference/compare.h's colour tolerance.
      EXPECT_NEAR(exr.planes.at(names[c])[i], want, 1e-4 + 3e-4 * std::abs(want)) << "pixel " << i;
    }
    // The rig's distant light, not its ambient, makes most of the colour.
    if (ref.images[0].rgb[i].x > 2.0 * (p.k.ke.x + 0.1 * p.k.ka.x)) ++beyond_ambient;
  }
  EXPECT_GT(compared, ref.px.size() / 2);
  EXPECT_GT(beyond_ambient, compared / 2);
}

TEST_F(BadInput, NoDefaultLightsLeavesAmbientAndEmissionOnly) {
  SceneSpec spec;
  spec.light = false;
  json doc = spec.document();
  doc["materials"][0]["emissiveFactor"] = {0.25, 0.5, 0.75};
  const CliRun r = render(write("emissive.gltf", doc), "--no-default-lights");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("default lights are off"), std::string::npos) << r.err;
  const ExrSummary s = summarize(out_ / "o.exr");
  EXPECT_GT(s.coverage, 0.5);
  // No light, no scene ambient: the emission and nothing else.
  EXPECT_NEAR(s.r, 0.25f, 1e-3f);
  EXPECT_NEAR(s.g, 0.5f, 1e-3f);
  EXPECT_NEAR(s.b, 0.75f, 1e-3f);
}

TEST_F(BadInput, OnlyDegenerateTrianglesRenderNothing) {
  SceneSpec spec;
  // Zero area (repeated and collinear vertices), and the same for normals.
  spec.positions = {0, 0, 0, 0, 0, 0, 1, 1, 0, 2, 2, 0};
  spec.indices = {0, 1, 2, 1, 2, 3, 0, 0, 0};
  const CliRun r = render(write("degenerate.gltf", spec.document()), "--quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = stats(out_ / "s.json");
  EXPECT_EQ(s["triangles_in"], 3);
  EXPECT_EQ(s["triangles_drawn"], 0);
  EXPECT_EQ(summarize(out_ / "o.exr").coverage, 0.0);
}

TEST_F(BadInput, CameraInsideAnObjectRenders) {
  // A closed box around the camera: every face crosses or lies behind the
  // near plane or is seen from inside.
  SceneSpec spec;
  spec.positions.clear();
  spec.normals.clear();
  for (int corner = 0; corner < 8; ++corner) {
    spec.positions.push_back(corner & 1 ? 4.0f : -4.0f);
    spec.positions.push_back(corner & 2 ? 4.0f : -4.0f);
    spec.positions.push_back(corner & 4 ? 7.0f : -1.0f);
    spec.normals.insert(spec.normals.end(), {0.0f, 0.0f, 1.0f});
  }
  spec.indices = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                  2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  json doc = spec.document();
  doc["materials"][0]["doubleSided"] = true;
  const CliRun r = render(write("inside.gltf", doc), "--quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(stats(out_ / "s.json")["triangles_in"], 12);
  EXPECT_GT(summarize(out_ / "o.exr").coverage, 0.99);  // walls all around
}

}  // namespace
