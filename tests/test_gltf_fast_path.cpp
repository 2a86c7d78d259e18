// The loader's fast path (scene/gltf_fast_parse.h: nodes and lights read
// from the JSON text, the rest by tinygltf) against the generic path
// (everything parsed by tinygltf, as before): for every file, the same
// Scene field by field and bit by bit (tests/scene_equality.h), the same
// warnings, or the same error. Files: the sample models (../shared/assets,
// skipped when absent), the default scenes, random many-light documents
// (.gltf and .glb) with valid and malformed nodes and lights, and cases of
// malformed light and node arrays whose messages must name the JSON path.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/gltf.h>

#include "base64.h"
#include "scene/gltf_fast_parse.h"
#include "scene/gltf_load_path.h"
#include "scene_equality.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;
using gltf::NodeParsing;

std::vector<unsigned char> readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
}

std::vector<unsigned char> bytesOf(const std::string& text) {
  return std::vector<unsigned char>(text.begin(), text.end());
}

Expected<LoadedScene> loadWith(NodeParsing parsing, const std::vector<unsigned char>& bytes,
                               const std::string& name, const fs::path& folder) {
  return gltf::loadGltfFromMemoryUsing(parsing, bytes.data(), bytes.size(), name, folder, {},
                                       nullptr);
}

// The JSON text of a .gltf or of a .glb's JSON chunk.
std::string jsonOf(const std::vector<unsigned char>& bytes) {
  if (bytes.size() >= 20 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    return std::string(reinterpret_cast<const char*>(bytes.data()) + 20,
                       std::min<size_t>(length, bytes.size() - 20));
  }
  return std::string(bytes.begin(), bytes.end());
}

bool fastPathReads(const std::vector<unsigned char>& bytes) {
  const std::string json = jsonOf(bytes);
  gltf::FastParse fast;
  return gltf::readNodesAndLights(json.data(), json.size(), fast);
}

// Both ways (and the default) give the same result; returns whether it
// was a Scene, with `error` the message otherwise.
bool expectSameLoad(const std::vector<unsigned char>& bytes, const std::string& name,
                    const fs::path& folder, std::string* error = nullptr) {
  const Expected<LoadedScene> fast = loadWith(NodeParsing::Fast, bytes, name, folder);
  const Expected<LoadedScene> generic = loadWith(NodeParsing::Generic, bytes, name, folder);
  const Expected<LoadedScene> automatic = loadWith(NodeParsing::Auto, bytes, name, folder);
  EXPECT_EQ(fast.ok(), generic.ok())
      << name << ": fast " << (fast.ok() ? "loads" : fast.error().message) << ", generic "
      << (generic.ok() ? "loads" : generic.error().message);
  EXPECT_EQ(automatic.ok(), generic.ok()) << name;
  if (fast.ok() != generic.ok() || automatic.ok() != generic.ok()) return false;
  if (!generic.ok()) {
    EXPECT_EQ(fast.error().message, generic.error().message) << name;
    EXPECT_EQ(fast.error().kind, generic.error().kind) << name;
    EXPECT_EQ(automatic.error().message, generic.error().message) << name;
    if (error) *error = generic.error().message;
    return false;
  }
  EXPECT_EQ(fast->warnings, generic->warnings) << name;
  EXPECT_EQ(automatic->warnings, generic->warnings) << name;
  EXPECT_EQ(testing::sceneDifference(fast->scene, generic->scene), "") << name;
  EXPECT_EQ(testing::sceneDifference(automatic->scene, generic->scene), "") << name;
  return true;
}

std::vector<fs::path> gltfFilesUnder(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(GltfFastPath, SampleModelsLoadTheSameBothWays) {
  const fs::path assets = fs::path(TESSERA_SHARED_DIR) / "assets";
  if (!fs::is_directory(assets))
    GTEST_SKIP() << assets << " is absent: the sample-model comparison needs ../shared/assets";
  const std::vector<fs::path> files = gltfFilesUnder(assets);
  ASSERT_FALSE(files.empty());
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::vector<unsigned char> bytes = readBytes(file);
    EXPECT_TRUE(fastPathReads(bytes)) << "the fast path does not read " << file;
    EXPECT_TRUE(expectSameLoad(bytes, file.string(), file.parent_path()));
  }
}

TEST(GltfFastPath, DefaultScenesLoadTheSameBothWays) {
  const fs::path dir = fs::path(TESSERA_SOURCE_DIR) / "assets" / "default";
  const std::vector<fs::path> files = gltfFilesUnder(dir);
  ASSERT_GE(files.size(), 2u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const std::vector<unsigned char> bytes = readBytes(file);
    EXPECT_TRUE(fastPathReads(bytes));
    EXPECT_TRUE(expectSameLoad(bytes, file.string(), file.parent_path()));
  }
}

// The fuzzers' seed corpus (tests/fuzz/corpus): valid and broken files.
TEST(GltfFastPath, FuzzSeedCorpusLoadsTheSameBothWays) {
  const fs::path corpus = fs::path(TESSERA_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
  int files = 0;
  for (const char* kind : {"gltf", "glb"}) {
    for (const auto& entry : fs::directory_iterator(corpus / kind)) {
      SCOPED_TRACE(entry.path().string());
      expectSameLoad(readBytes(entry.path()), std::string("fuzz.") + kind,
                     fs::temp_directory_path());
      ++files;
    }
  }
  EXPECT_GE(files, 20);
}

// ---- Random documents of many nodes and lights ----

// Writes glTF JSON with the variety the two paths must agree on: numbers
// as integers, negative zero, exponents and out-of-int ranges; names with
// escapes and UTF-8; keys in any order, some escaped, unknown keys, nulls,
// extras of any shape; and, at rate `bad`, fields of the wrong type or
// length, indices out of range, missing light types.
class DocumentWriter {
 public:
  DocumentWriter(uint32_t seed, double bad) : rng_(seed), bad_(bad) {}

  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool bad() { return chance(bad_); }

  std::string ws() {
    static const char* kSpaces[] = {"", "", "", " ", "\n  ", "\t", "\r\n"};
    return loose_ ? kSpaces[uniform(0, 6)] : "";
  }

  // A number in [lo, hi) in one of several spellings (an integer only
  // when `integers`: truncation may leave the range's meaning, e.g. 0).
  std::string real(double lo, double hi, bool integers = true) {
    const double v = std::uniform_real_distribution<double>(lo, hi)(rng_);
    char buf[40];
    switch (uniform(0, integers ? 5 : 4)) {
      case 0:
        std::snprintf(buf, sizeof buf, "%.17g", v);
        break;
      case 1:
        std::snprintf(buf, sizeof buf, "%.3e", v);
        break;
      case 2:
        std::snprintf(buf, sizeof buf, "%.9g", v);
        break;
      case 3:
        std::snprintf(buf, sizeof buf, "%.6fE+0", v);
        break;
      case 4:
        std::snprintf(buf, sizeof buf, "%.2f", v);
        break;
      default:
        std::snprintf(buf, sizeof buf, "%d", static_cast<int>(v));
        break;  // an integer
    }
    return buf;
  }
  // A number, with `edges` (or when bad) sometimes an edge case of
  // nlohmann's integer/float split, which may be out of the range.
  std::string number(double lo, double hi, bool edges = false, bool integers = true) {
    if ((edges && chance(0.03)) || bad()) {
      static const char* kEdges[] = {"-0",
                                     "0",
                                     "-0.0",
                                     "1e-400",
                                     "3000000000",
                                     "-3000000000",
                                     "18446744073709551615",
                                     "18446744073709551616",
                                     "-9223372036854775809",
                                     "1E2",
                                     "0.5e-1",
                                     "2147483648"};
      return kEdges[uniform(0, 11)];
    }
    return real(lo, hi, integers);
  }
  std::string numbers(size_t n, double lo, double hi, bool edges = false, bool integers = true) {
    std::vector<std::string> items;
    if (bad()) n = static_cast<size_t>(uniform(0, 5));
    for (size_t i = 0; i < n; ++i) items.push_back(number(lo, hi, edges, integers));
    if (bad())
      items.insert(items.begin() + uniform(0, static_cast<int>(items.size())), anyValue(1));
    if (bad()) items.push_back("null");
    return array(items);
  }
  std::string array(const std::vector<std::string>& items) {
    std::string s = "[" + ws();
    for (size_t i = 0; i < items.size(); ++i) s += (i ? "," + ws() : "") + items[i] + ws();
    return s + "]";
  }
  std::string key(const std::string& k) {
    // Now and then a key spelled with an escape: the same key to JSON.
    if (chance(0.02) && !k.empty()) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(k[0]));
      return "\"" + std::string(buf) + k.substr(1) + "\"";
    }
    return "\"" + k + "\"";
  }
  std::string object(std::vector<std::pair<std::string, std::string>> members) {
    std::shuffle(members.begin(), members.end(), rng_);
    if (chance(0.05)) members.emplace_back("unknownKey", anyValue(2));
    std::string s = "{" + ws();
    for (size_t i = 0; i < members.size(); ++i)
      s += (i ? "," + ws() : "") + key(members[i].first) + ws() + ":" + ws() + members[i].second +
           ws();
    return s + "}";
  }
  std::string name(const std::string& base) {
    switch (uniform(0, 9)) {
      case 0:
        return "\"" + base + " \\\"quoted\\\" \\\\ \\/\"";
      case 1:
        return "\"" + base + " caf\xC3\xA9 \\u00e9 \\ud83d\\ude00\"";
      case 2:
        return "\"" + base + "\\n\\t\\b\\f\\r\"";
      default:
        return "\"" + base + "\"";
    }
  }
  std::string anyValue(int depth) {
    switch (uniform(0, depth > 0 ? 7 : 5)) {
      case 0:
        return "null";
      case 1:
        return "true";
      case 2:
        return "false";
      case 3:
        return number(-10, 10);
      case 4:
        return name("s");
      case 5:
        return "[]";
      case 6:
        return array({anyValue(depth - 1), anyValue(depth - 1)});
      default:
        return object({{"a", anyValue(depth - 1)}, {"b", "null"}});
    }
  }

  // extras.phong of a light: the fields SceneBuilder reads, in every shape.
  std::string phong() {
    std::vector<std::pair<std::string, std::string>> fields;
    auto triple = [&](double lo, double hi, bool integers = true) {
      if (bad()) {
        switch (uniform(0, 5)) {
          case 0:
            return std::string("[]");
          case 1:
            return std::string("[1, null, 2, 3]");  // the null is dropped: valid
          case 2:
            return std::string("[[], 1, 2, 3]");  // [] is null, dropped too
          case 3:
            return std::string("\"red\"");
          case 4:
            return std::string("{}");
          default:
            return numbers(3, -1, 1);
        }
      }
      return numbers(3, lo, hi, false, integers);
    };
    if (chance(0.3)) fields.emplace_back("ambient", triple(0, 0.1));
    if (chance(0.3)) fields.emplace_back("diffuse", triple(0, 1));
    if (chance(0.3)) fields.emplace_back("specular", triple(0, 1));
    if (chance(0.8)) fields.emplace_back("attenuation", triple(0.1, 2, false));
    if (chance(0.3)) fields.emplace_back("spotExponent", bad() ? anyValue(1) : number(0, 8));
    if (chance(0.05)) fields.emplace_back("ambient2", "null");
    if (bad()) return anyValue(2);  // phong that is no object (or null, or empty)
    return object(fields);
  }

  std::string light(size_t index) {
    static const char* kTypes[] = {"point", "spot", "directional"};
    std::vector<std::pair<std::string, std::string>> m;
    std::string type = kTypes[uniform(0, 2)];
    if (bad()) type = chance(0.5) ? "area" : "";
    if (!type.empty())
      m.emplace_back("type", "\"" + type + "\"");
    else if (chance(0.5))
      m.emplace_back("type", "7");
    if (chance(0.8)) m.emplace_back("name", name("light " + std::to_string(index)));
    if (chance(0.9)) m.emplace_back("color", numbers(3, 0, 1));
    if (chance(0.7)) m.emplace_back("intensity", bad() ? anyValue(1) : number(0, 5));
    if (chance(0.8)) m.emplace_back("range", bad() ? "-1" : number(0.5, 10));
    if (type == "spot" ? !bad() : chance(0.05)) {
      std::vector<std::pair<std::string, std::string>> spot;
      if (chance(0.9)) spot.emplace_back("innerConeAngle", number(0, 0.5));
      if (chance(0.9)) spot.emplace_back("outerConeAngle", bad() ? "2" : number(0.5, 1.5));
      if (chance(0.1)) spot.emplace_back("extras", anyValue(2));
      m.emplace_back("spot", bad() ? "[]" : object(spot));
    }
    if (chance(0.6))
      m.emplace_back("extras", chance(0.9) ? object({{"phong", phong()}}) : anyValue(2));
    if (chance(0.05)) m.emplace_back("extensions", object({{"EXT_x", anyValue(1)}}));
    if (bad()) return anyValue(1);  // not an object
    return object(m);
  }

  // Node i of n; children only among later nodes, each node one parent.
  std::string node(size_t i, size_t n, size_t lights, std::vector<bool>& has_parent) {
    std::vector<std::pair<std::string, std::string>> m;
    if (chance(0.8)) m.emplace_back("name", name("node " + std::to_string(i)));
    const bool mesh = chance(0.2);
    if (mesh) m.emplace_back("mesh", bad() ? (chance(0.5) ? "1.0" : "5") : "0");
    if (chance(0.3)) {
      if (chance(0.5)) {
        std::vector<std::string> mat;
        const double s = 0.5 + uniform(0, 10) * 0.1;
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r)
            mat.push_back(c == r            ? (c == 3 ? "1" : real(s, s, false))
                          : c == 3 && r < 3 ? number(-5, 5, true)
                                            : "0");
        if (bad()) mat.pop_back();
        m.emplace_back("matrix", array(mat));
      } else {
        m.emplace_back("matrix", chance(0.5) ? "[]" : "\"none\"");
      }
    }
    if (chance(0.7)) m.emplace_back("translation", numbers(3, -20, 20, true));
    if (chance(0.3)) m.emplace_back("rotation", numbers(4, 0.1, 1, false, false));
    if (chance(0.3)) m.emplace_back("scale", numbers(3, 0.5, 2, false, false));
    if (!mesh && chance(0.05)) m.emplace_back("weights", numbers(2, 0, 1));  // unused without one
    if (chance(0.2) && i + 1 < n) {
      std::vector<std::string> children;
      for (int k = 0; k < uniform(1, 3); ++k) {
        const size_t c =
            static_cast<size_t>(uniform(static_cast<int>(i) + 1, static_cast<int>(n) - 1));
        if (!has_parent[c]) {
          has_parent[c] = true;
          children.push_back(std::to_string(c));
        }
      }
      if (bad()) children.push_back(chance(0.5) ? std::to_string(n + 3) : "1.5");
      if (!children.empty()) m.emplace_back("children", array(children));
    }
    if (lights > 0 && chance(0.8)) {
      std::string index = std::to_string(uniform(0, static_cast<int>(lights) - 1));
      if (chance(0.05)) index += ".0";  // a real number that is an integer: accepted
      if (bad()) {
        static const char* kBad[] = {"-1", "1.5", "\"0\"", "null", "{}", "99999", "4294967296"};
        index = kBad[uniform(0, 6)];
      }
      std::vector<std::pair<std::string, std::string>> khr = {{"light", index}};
      if (bad()) khr.clear();
      std::vector<std::pair<std::string, std::string>> ext = {{"KHR_lights_punctual", object(khr)}};
      if (chance(0.02)) ext.emplace_back("EXT_other", object({{"light", "3"}}));
      if (bad()) ext = {{"KHR_lights_punctual", "7"}};  // not an object: ignored
      m.emplace_back("extensions", object(ext));
    }
    if (chance(0.05)) m.emplace_back("extras", anyValue(2));
    if (bad()) return chance(0.5) ? "3" : "null";  // a node that is no object
    return object(m);
  }

  // A document of n nodes, `lights` lights and one triangle mesh; the
  // buffer as a data URI (binary: the GLB's BIN chunk).
  std::string document(size_t n, size_t lights, bool binary, bool loose) {
    loose_ = loose;
    std::vector<std::string> nodes, light_list, roots;
    std::vector<bool> has_parent(n, false);
    for (size_t i = 0; i < n; ++i) nodes.push_back(node(i, n, lights, has_parent));
    for (size_t i = 0; i < n; ++i)
      if (!has_parent[i]) roots.push_back(std::to_string(i));
    for (size_t i = 0; i < lights; ++i) light_list.push_back(light(i));
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::vector<uint8_t> bin(positions.size() * 4);
    std::memcpy(bin.data(), positions.data(), bin.size());
    std::string buffer =
        "{\"byteLength\": 36" +
        (binary ? std::string()
                : ", \"uri\": \"data:application/octet-stream;base64," + base64(bin) + "\"") +
        "}";
    std::vector<std::pair<std::string, std::string>> root = {
        {"asset", "{\"version\": \"2.0\"}"},
        {"buffers", "[" + buffer + "]"},
        {"bufferViews", "[{\"buffer\": 0, \"byteLength\": 36}]"},
        {"accessors",
         "[{\"bufferView\": 0, \"componentType\": 5126, \"count\": 3, \"type\": \"VEC3\"}]"},
        {"meshes", "[{\"primitives\": [{\"attributes\": {\"POSITION\": 0}}]}]"},
        {"nodes", array(nodes)},
        {"scenes", "[{\"nodes\": " + array(roots) + "}]"},
        {"scene", "0"},
        {"extensionsUsed", "[\"KHR_lights_punctual\"]"},
        {"extensions", object({{"KHR_lights_punctual", object({{"lights", array(light_list)}})}})},
    };
    std::string json = object(root);
    if (!binary) return json;
    while (json.size() % 4 != 0) json += ' ';
    std::string glb = "glTF";
    auto put32 = [&](uint32_t v) {
      for (int k = 0; k < 4; ++k) glb += static_cast<char>((v >> (8 * k)) & 0xFF);
    };
    put32(2);
    put32(static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
    put32(static_cast<uint32_t>(json.size()));
    glb += "JSON" + json;
    put32(static_cast<uint32_t>(bin.size()));
    glb += std::string("BIN\0", 4);
    glb.append(reinterpret_cast<const char*>(bin.data()), bin.size());
    return glb;
  }

 private:
  std::mt19937 rng_;
  double bad_;
  bool loose_ = false;
};

// Property: over random documents, nearly valid and badly broken, .gltf
// and .glb, the fast path gives the generic path's Scene or error.
TEST(GltfFastPath, RandomManyLightDocumentsLoadTheSameBothWays) {
  int loaded = 0, failed = 0;
  for (uint32_t seed = 1; seed <= 240; ++seed) {
    const double bad = seed % 3 == 0 ? 0.02 : seed % 3 == 1 ? 0.0002 : 0.0;
    DocumentWriter writer(seed, bad);
    const bool binary = seed % 4 == 0;
    const size_t lights = 1 + seed % 97 * 3;
    const std::string doc = writer.document(lights + seed % 13, lights, binary, seed % 2 == 0);
    const std::string name = "random" + std::to_string(seed) + (binary ? ".glb" : ".gltf");
    SCOPED_TRACE(name);
    const std::vector<unsigned char> bytes = bytesOf(doc);
    if (bad == 0.0) {
      EXPECT_TRUE(fastPathReads(bytes)) << "the fast path does not read " << name;
    }
    (expectSameLoad(bytes, name, fs::temp_directory_path()) ? loaded : failed)++;
  }
  // Both outcomes are exercised: scenes to compare and errors to compare.
  EXPECT_GE(loaded, 100);
  EXPECT_GE(failed, 40);
}

// The many-light shape the benchmarks load (bench/many_lights_gltf.cpp):
// every light a node with a translation, spots rotated, phong attenuation.
TEST(GltfFastPath, ManyLightSceneLoadsTheSameBothWays) {
  DocumentWriter writer(2026, 0.0);
  const std::string doc = writer.document(3000, 3000, false, true);
  const std::vector<unsigned char> bytes = bytesOf(doc);
  ASSERT_TRUE(fastPathReads(bytes));
  ASSERT_TRUE(expectSameLoad(bytes, "many.gltf", fs::temp_directory_path()));
  const Expected<LoadedScene> loaded = loadWith(NodeParsing::Auto, bytes, "many.gltf", ".");
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(loaded->scene.nodes.size(), 3000u);
  EXPECT_GT(loaded->scene.lights.size(), 2000u);  // 80% of the nodes carry one
}

// ---- Malformed node and light arrays ----

std::string withArrays(const std::string& nodes, const std::string& lights) {
  return R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": )" + nodes +
         R"(, "extensions": {"KHR_lights_punctual": {"lights": )" + lights + "}}}";
}

// The error both ways, which must contain `expected`.
void expectError(const std::string& doc, const std::string& expected) {
  std::string error;
  EXPECT_FALSE(expectSameLoad(bytesOf(doc), "bad.gltf", ".", &error)) << doc;
  EXPECT_NE(error.find(expected), std::string::npos)
      << "error: " << error << "\nexpected: " << expected;
  EXPECT_EQ(error.rfind("bad.gltf: ", 0), 0u) << error;  // names the file
}

const char* kPoint = R"({"type": "point"})";

TEST(GltfFastPath, MalformedLightsAndNodesNameTheJsonPath) {
  expectError(withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 2}}}])",
                         std::string("[") + kPoint + "," + kPoint + "]"),
              "nodes[0].extensions.KHR_lights_punctual.light refers to light 2.000000, which "
              "does not exist (the file has 2)");
  expectError(withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": "0"}}}])",
                         std::string("[") + kPoint + "]"),
              "nodes[0].extensions.KHR_lights_punctual.light must be a light index");
  expectError(
      withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 1}}}])",
                 std::string("[") + kPoint + R"(, {"type": "point", "color": [1, 2]}])"),
      "extensions.KHR_lights_punctual.lights[1].color must be an array of 3 finite numbers");
  expectError(withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 0}}}])",
                         R"([{"type": "spot", "spot": {"outerConeAngle": 2}}])"),
              "extensions.KHR_lights_punctual.lights[0].spot cone angles must be finite and in "
              "[0, pi/2]");
  expectError(withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 0}}}])",
                         R"([{"type": "point", "extras": {"phong": {"attenuation": [0, 0, 0]}}}])"),
              "extensions.KHR_lights_punctual.lights[0].extras.phong.attenuation must be 3 "
              "numbers >= 0, not all zero");
  expectError(withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 0}}}])",
                         R"([{"type": "point", "extras": {"phong": 3}}])"),
              "extensions.KHR_lights_punctual.lights[0].extras.phong must be a JSON object");
  expectError(withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 0}}}])",
                         R"([{"type": "point", "extras": {"phong": {"diffuse": [1, "x", 1]}}}])"),
              "extensions.KHR_lights_punctual.lights[0].extras.phong.diffuse must be an array of "
              "3 finite numbers");
  expectError(withArrays(R"([{"matrix": [1, 0, 0]}])", "[]"),
              "nodes[0].matrix must have 16 numbers");
  expectError(withArrays(R"([{"translation": [1, 0]}])", "[]"),
              "nodes[0].translation must have 3 numbers");
  expectError(withArrays(R"([{"rotation": [0, 0, 0, 0]}])", "[]"),
              "nodes[0].rotation is not a rotation quaternion");
  expectError(withArrays(R"([{"children": [1]}, {"children": [0]}])", "[]"),
              "is its own ancestor (a cycle in the node hierarchy)");
  expectError(withArrays(R"([{"children": [7]}])", "[]"),
              "nodes[0].children[0] refers to node 7, which does not exist (the file has 1)");
  expectError(withArrays(R"([{"mesh": 3}])", "[]"),
              "nodes[0].mesh refers to mesh 3, which does not exist (the file has 0)");
}

// What tinygltf itself refuses keeps tinygltf's message, and JSON that is
// not JSON keeps the parser's (line and column of the full file).
TEST(GltfFastPath, MalformedArraysKeepTheParsersMessages) {
  expectError(withArrays("[3]", "[]"), "`nodes' does not contain an JSON object.");
  expectError(withArrays("[{}]", R"([{"name": "no type"}])"), "'type' property is missing");
  expectError(withArrays("[{}]", R"([{"type": "spot"}])"), "Spot light description not found.");
  expectError(withArrays("[{}]", R"([{"type": "point", "color": [1, 2, 3,]}])"), "parse error");
  expectError(withArrays(R"([{"name": "a" "b"}])", "[]"), "parse error");
  expectError(withArrays(R"([{"translation": [1e400, 0, 0]}])", "[]"), "number overflow");
  expectError(withArrays("[{}]", "[{\"type\": \"point\", \"name\": \"\x01\"}]"), "parse error");
  expectError(withArrays("[{}]", "[{\"type\": \"point\", \"name\": \"\\ud800\"}]"), "parse error");
  expectError(withArrays("[{}]", "[{\"type\": \"point\", \"name\": \"\xC0\xAF\"}]"), "parse error");
  // After the arrays: the position reported is the full file's.
  std::string late = withArrays("[{}]", "[" + std::string(kPoint) + "]");
  late.insert(late.size() - 1, ", \"x\": tru");
  expectError(late, "parse error");
}

// A document with one triangle mesh (used by two meshes) and the given node
// and light arrays.
std::string withMesh(const std::string& nodes, const std::string& lights) {
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::vector<uint8_t> bin(positions.size() * 4);
  std::memcpy(bin.data(), positions.data(), bin.size());
  return R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
         base64(bin) + R"("}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]},
               {"primitives": [{"attributes": {"POSITION": 0}}]}],
    "nodes": )" +
         nodes + R"(, "extensions": {"KHR_lights_punctual": {"lights": )" + lights + "}}}";
}

// One value at a time where nlohmann's integers, tinygltf's int
// conversions (wrapping to 32 bits), its dropping of nulls and empty
// containers from Values and its partly numeric arrays decide the outcome:
// each document loads, or fails, the same both ways.
TEST(GltfFastPath, EdgeValuesLoadTheSameBothWays) {
  const std::string two_lights = R"([{"type": "point"}, {"type": "spot", "spot": {}}])";
  auto lightNode = [](const std::string& index) {
    return R"([{"children": [1]}, {"extensions": {"KHR_lights_punctual": {"light": )" + index +
           "}}}]";
  };
  auto light = [](const std::string& members) { return "[{" + members + "}]"; };
  std::vector<std::string> docs;
  for (const char* index : {"0", "1", "0.0", "-0", "1e0", "4294967296", "4294967297", "-4294967295",
                            "4294967296.0", "9223372036854775808", "18446744073709551617",
                            "18446744073709551616", "null", "[]", "[1]", "true", "\"1\""})
    docs.push_back(withMesh(lightNode(index), two_lights));
  for (const char* value : {"0", "1", "0.0", "4294967296", "4294967297", "-4294967295", "\"0\"",
                            "true", "null", "1e0"}) {
    const std::string v = value;
    docs.push_back(withMesh("[{\"mesh\": " + v + "}]", "[]"));
    docs.push_back(withMesh("[{\"camera\": " + v + "}]", "[]"));
    docs.push_back(withMesh("[{\"skin\": " + v + "}]", "[]"));
    docs.push_back(withMesh("[{\"children\": [" + v + "]}, {}]", "[]"));
  }
  for (const char* array :
       {"[1, -0, 3]", "[1e-400, 0, -1e-400]", "[18446744073709551615, 0, 0]", "[1, null, 2]",
        "[1, 2, 3, \"x\"]", "[1, \"x\", 2, 3]", "[]", "[[], 1, 2]", "\"1 2 3\"", "{}"}) {
    const std::string a = array;
    docs.push_back(withMesh("[{\"translation\": " + a + "}]", "[]"));
    docs.push_back(withMesh("[{\"scale\": " + a + "}]", "[]"));
    docs.push_back(withMesh("[{\"rotation\": " + a + "}]", "[]"));
    docs.push_back(withMesh("[{\"matrix\": " + a + ", \"translation\": [1, 2, 3]}]", "[]"));
    docs.push_back(withMesh("[{\"mesh\": 0, \"weights\": " + a + "}]", "[]"));
    docs.push_back(withMesh(lightNode("0"), light("\"type\": \"point\", \"color\": " + a)));
  }
  docs.push_back(withMesh(
      R"([{"matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 1,2,3,1], "translation": [9, 9, 9]}])", "[]"));
  for (const char* number :
       {"1", "0.5", "3000000000", "4294967297", "-0", "\"1\"", "null", "[]", "[2]", "1e-400"}) {
    const std::string n = number;
    for (const char* field : {"intensity", "range"})
      docs.push_back(withMesh(lightNode("0"),
                              light("\"type\": \"point\", \"" + std::string(field) + "\": " + n)));
    for (const char* field : {"innerConeAngle", "outerConeAngle"})
      docs.push_back(withMesh(lightNode("0"), light("\"type\": \"spot\", \"spot\": {\"" +
                                                    std::string(field) + "\": " + n + "}")));
    docs.push_back(withMesh(
        lightNode("0"),
        light(R"("type": "spot", "spot": {}, "extras": {"phong": {"spotExponent": )" + n + "}}")));
  }
  for (const char* triple :
       {"[1, 1, 1]", "[1.0, 4294967296, 0]", "[3000000000, 1, 1]", "[4294967297, 0, 0]",
        "[1, null, 2, 3]", "[[], 1, 2, 3]", "[{}, 1, 2, 3]", "[[0], 1, 2, 3]", "[1, 2]", "[]",
        "[null]", "{}", "{\"a\": 1}", "null", "\"red\"", "7", "[1, 2, \"3\"]", "[1e39, 1, 1]"})
    for (const char* field : {"ambient", "diffuse", "specular", "attenuation"})
      docs.push_back(
          withMesh(lightNode("0"), light("\"type\": \"point\", \"extras\": {\"phong\": {\"" +
                                         std::string(field) + "\": " + triple + "}}")));
  for (const char* phong : {"[]", "[null]", "[[]]", "[1]", "{}", "{\"ambient\": null}", "\"x\"",
                            "null", "true", "0", "{\"x\": {}}"})
    docs.push_back(withMesh(lightNode("0"), light("\"type\": \"point\", \"extras\": {\"phong\": " +
                                                  std::string(phong) + "}")));
  for (const char* extras : {"[]", "\"x\"", "null", "{}", "{\"phong\": null}", "[{\"phong\": 1}]"})
    docs.push_back(
        withMesh(lightNode("0"), light("\"type\": \"point\", \"extras\": " + std::string(extras))));
  for (const char* ext : {"5", "{}", "[]", "{\"light\": 0, \"other\": [1]}", "null"})
    docs.push_back(withMesh(
        "[{\"extensions\": {\"KHR_lights_punctual\": " + std::string(ext) + "}}]", two_lights));
  for (const char* members :
       {R"("type": "point", "spot": "x")",
        R"("type": "directional", "spot": {"outerConeAngle": 9})",
        R"("type": "spot", "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.2})",
        R"("type": "area")", R"("type": "point", "name": "caf\u00e9 \ud83d\ude00")",
        R"("type": "point", "name": 5)", R"("type": "point", "color": [1, 2, 3], "intensity": 2)"})
    docs.push_back(withMesh(lightNode("0"), light(members)));
  int loaded = 0;
  for (const std::string& doc : docs) {
    SCOPED_TRACE(doc);
    loaded += expectSameLoad(bytesOf(doc), "edge.gltf", ".");
  }
  EXPECT_GT(loaded, static_cast<int>(docs.size()) / 3);
}

// Duplicate keys (nlohmann keeps the last) and other shapes the fast path
// leaves to tinygltf: the same Scene either way.
TEST(GltfFastPath, ShapesLeftToTinygltfLoadTheSame) {
  const std::string docs[] = {
      withArrays(R"([{"translation": [1, 2, 3], "translation": [4, 5, 6]}])", "[]"),
      withArrays(R"([{"extensions": {"KHR_lights_punctual": {"light": 0, "light": 1}}}])",
                 std::string("[") + kPoint + "," + kPoint + "]"),
      R"({"asset": {"version": "2.0"}, "nodes": [{"name": "a"}], "nodes": [{"name": "b"}]})",
      R"({"asset": {"version": "2.0"}, "nodes": {"0": {}}, "scenes": [{"nodes": []}]})",
      R"({"asset": {"version": "2.0"}, "extensions": {"KHR_lights_punctual": {"lights": 5}},
          "nodes": [{"extensions": {"KHR_lights_punctual": {"light": 0}}}]})",
      "\xEF\xBB\xBF" + withArrays("[{}]", "[]"),  // a byte order mark
  };
  for (const std::string& doc : docs) expectSameLoad(bytesOf(doc), "shape.gltf", ".");
}

// The text tinygltf gets on the fast path is the document with the two
// arrays replaced by [] and nothing else changed.
TEST(GltfFastPath, ReducedTextIsTheDocumentWithoutTheArrays) {
  const std::string doc =
      withArrays(R"([{"name": "n"}, {"children": [0]}])", "[" + std::string(kPoint) + "]");
  gltf::FastParse fast;
  ASSERT_TRUE(gltf::readNodesAndLights(doc.data(), doc.size(), fast));
  EXPECT_TRUE(fast.has_nodes);
  EXPECT_TRUE(fast.has_lights);
  ASSERT_EQ(fast.cuts.size(), 2u);
  EXPECT_EQ(doc.substr(fast.cuts[0].begin, fast.cuts[0].end - fast.cuts[0].begin),
            R"([{"name": "n"}, {"children": [0]}])");
  EXPECT_EQ(doc.substr(fast.cuts[1].begin, fast.cuts[1].end - fast.cuts[1].begin),
            "[" + std::string(kPoint) + "]");
  EXPECT_EQ(gltf::reducedText(doc.data(), doc.size(), fast.cuts), withArrays("[]", "[]"));
  ASSERT_EQ(fast.records.nodes.size(), 2u);
  EXPECT_EQ(fast.records.nodes[0].name, "n");
  ASSERT_EQ(fast.records.childrenOf(fast.records.nodes[1]).size(), 1u);
  EXPECT_EQ(fast.records.childrenOf(fast.records.nodes[1])[0], 0);
  ASSERT_EQ(fast.records.lights.size(), 1u);
  EXPECT_EQ(fast.records.lights[0].type, "point");
}

// loadGltf reads the file itself (into huge pages): the same as reading
// it and loading the bytes.
TEST(GltfFastPath, LoadGltfEqualsLoadingTheBytes) {
  DocumentWriter writer(77, 0.0);
  const fs::path dir =
      fs::temp_directory_path() / ("tessera_fast_path_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "lights.gltf";
  {
    std::ofstream out(file, std::ios::binary);
    out << writer.document(500, 400, false, true);
  }
  const std::vector<unsigned char> bytes = readBytes(file);
  const Expected<LoadedScene> a = loadGltf(file);
  const Expected<LoadedScene> b =
      loadGltfFromMemory(bytes.data(), bytes.size(), file.string(), dir);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(testing::sceneDifference(a->scene, b->scene), "");
  EXPECT_EQ(a->warnings, b->warnings);
  // The reading errors of readFileLimited, word for word.
  const Expected<LoadedScene> missing = loadGltf(dir / "missing.gltf");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, (dir / "missing.gltf").string() + ": no such file");
  const Expected<LoadedScene> folder = loadGltf(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().message, dir.string() + ": not a regular file");
  LoadOptions small;
  small.max_file_bytes = 100;
  const Expected<LoadedScene> big = loadGltf(file, small);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().kind, ErrorKind::Resource);
  EXPECT_EQ(big.error().message, file.string() + ": is " + std::to_string(bytes.size()) +
                                     " bytes, over the limit of 100 bytes");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tessera
