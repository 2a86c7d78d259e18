// Writes the many-light benchmark scene (bench/many_lights_scene.h: the
// ~250k-triangle field and N point and spot lights) as a glTF file, the
// input of the load benchmarks (bench/bench_load.cpp, bench/results/load.md):
//
//   tessera_many_lights_gltf LIGHTS OUT.gltf|OUT.glb [--compact]
//
// Geometry goes into OUT.bin next to a .gltf (the GLB's BIN chunk for a
// .glb). Every light is a KHR_lights_punctual light with its own node
// (translation, and for spots a rotation taking -Z to its direction), its
// Phong attenuation in extras.phong; the JSON is indented two spaces as
// exporters write it (--compact: no whitespace). Numbers are printed with 9
// significant digits, so every float of the Scene round-trips.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "many_lights_scene.h"

namespace {

using namespace tessera;

// A JSON writer for this one document: objects and arrays opened and closed
// in order, commas and indentation handled here.
class JsonOut {
 public:
  explicit JsonOut(bool compact) : compact_(compact) {}

  void open(char bracket) {
    item();
    text_ += bracket;
    first_.push_back(true);
  }
  void close(char bracket) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) newline();
    text_ += bracket;
  }
  void key(const char* name) {
    item();
    text_ += '"';
    text_ += name;
    text_ += compact_ ? "\":" : "\": ";
    pending_key_ = true;
  }
  void number(double v) {
    item();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    text_ += buf;
  }
  void integer(long long v) {
    item();
    text_ += std::to_string(v);
  }
  void string(const std::string& s) {  // names and URIs only: no escapes needed
    item();
    text_ += '"';
    text_ += s;
    text_ += '"';
  }
  // A short array of numbers on one line.
  template <class Range>
  void numbers(const Range& values) {
    item();
    text_ += '[';
    bool first = true;
    for (double v : values) {
      if (!first) text_ += compact_ ? "," : ", ";
      first = false;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.9g", v);
      text_ += buf;
    }
    text_ += ']';
  }
  const std::string& text() const { return text_; }

 private:
  void item() {
    if (pending_key_) {
      pending_key_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) text_ += ',';
    first_.back() = false;
    newline();
  }
  void newline() {
    if (compact_) return;
    text_ += '\n';
    text_.append(2 * first_.size(), ' ');
  }
  bool compact_;
  bool pending_key_ = false;
  std::vector<bool> first_;
  std::string text_;
};

struct View {
  size_t offset, length;
};

template <class T>
View append(std::vector<unsigned char>& bin, const std::vector<T>& values) {
  while (bin.size() % 4 != 0) bin.push_back(0);
  const View view{bin.size(), values.size() * sizeof(T)};
  bin.resize(bin.size() + view.length);
  if (view.length > 0) std::memcpy(bin.data() + view.offset, values.data(), view.length);
  return view;
}

// The unit quaternion (x, y, z, w) turning -Z onto the unit vector d.
std::array<double, 4> rotationFromMinusZ(const Vec3& d) {
  const glm::dvec3 a(0.0, 0.0, -1.0), b = glm::normalize(glm::dvec3(d));
  const glm::dvec3 axis = glm::cross(a, b);
  const double w = 1.0 + glm::dot(a, b);
  const double n = std::sqrt(glm::dot(axis, axis) + w * w);
  return {axis.x / n, axis.y / n, axis.z / n, w / n};
}

std::string writeDocument(const Scene& scene, const std::string& bin_uri, bool compact,
                          std::vector<unsigned char>& bin) {
  JsonOut j(compact);
  j.open('{');
  j.key("asset");
  j.open('{');
  j.key("version");
  j.string("2.0");
  j.key("generator");
  j.string("tessera_many_lights_gltf");
  j.close('}');
  j.key("extensionsUsed");
  j.open('[');
  j.string("KHR_lights_punctual");
  j.close(']');

  // Buffer views and accessors: per mesh, positions, normals, indices.
  struct MeshViews {
    View positions, normals, indices;
  };
  std::vector<MeshViews> mesh_views;
  for (const Mesh& m : scene.meshes)
    mesh_views.push_back(
        {append(bin, m.positions), append(bin, m.normals), append(bin, m.indices)});
  j.key("buffers");
  j.open('[');
  j.open('{');
  if (!bin_uri.empty()) {
    j.key("uri");
    j.string(bin_uri);
  }
  j.key("byteLength");
  j.integer(static_cast<long long>(bin.size()));
  j.close('}');
  j.close(']');
  j.key("bufferViews");
  j.open('[');
  for (const MeshViews& v : mesh_views)
    for (const View& view : {v.positions, v.normals, v.indices}) {
      j.open('{');
      j.key("buffer");
      j.integer(0);
      j.key("byteOffset");
      j.integer(static_cast<long long>(view.offset));
      j.key("byteLength");
      j.integer(static_cast<long long>(view.length));
      j.close('}');
    }
  j.close(']');
  j.key("accessors");
  j.open('[');
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    Vec3 lo(INFINITY), hi(-INFINITY);
    for (const Vec3& p : mesh.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    for (int k = 0; k < 3; ++k) {
      j.open('{');
      j.key("bufferView");
      j.integer(static_cast<long long>(3 * m + static_cast<size_t>(k)));
      j.key("componentType");
      j.integer(k == 2 ? 5125 : 5126);
      j.key("count");
      j.integer(static_cast<long long>(k == 2 ? mesh.indices.size() : mesh.positions.size()));
      j.key("type");
      j.string(k == 2 ? "SCALAR" : "VEC3");
      if (k == 0) {
        j.key("min");
        j.numbers(std::array<double, 3>{lo.x, lo.y, lo.z});
        j.key("max");
        j.numbers(std::array<double, 3>{hi.x, hi.y, hi.z});
      }
      j.close('}');
    }
  }
  j.close(']');

  j.key("materials");
  j.open('[');
  for (size_t k = 0; k < scene.materials.size(); ++k) {
    const Material& m = scene.materials[k];
    j.open('{');
    j.key("name");
    j.string("material " + std::to_string(k));
    j.key("extras");
    j.open('{');
    j.key("phong");
    j.open('{');
    j.key("ambient");
    j.numbers(std::array<double, 3>{m.ambient.x, m.ambient.y, m.ambient.z});
    j.key("diffuse");
    j.numbers(std::array<double, 3>{m.diffuse.x, m.diffuse.y, m.diffuse.z});
    j.key("specular");
    j.numbers(std::array<double, 3>{m.specular.x, m.specular.y, m.specular.z});
    j.key("shininess");
    j.number(m.shininess);
    j.close('}');
    j.close('}');
    j.close('}');
  }
  j.close(']');
  j.key("meshes");
  j.open('[');
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    j.open('{');
    j.key("name");
    j.string("mesh " + std::to_string(m));
    j.key("primitives");
    j.open('[');
    j.open('{');
    j.key("attributes");
    j.open('{');
    j.key("POSITION");
    j.integer(static_cast<long long>(3 * m));
    j.key("NORMAL");
    j.integer(static_cast<long long>(3 * m + 1));
    j.close('}');
    j.key("indices");
    j.integer(static_cast<long long>(3 * m + 2));
    j.key("material");
    j.integer(scene.meshes[m].material);
    j.close('}');
    j.close(']');
    j.close('}');
  }
  j.close(']');

  const Camera& camera = *scene.camera;
  j.key("cameras");
  j.open('[');
  j.open('{');
  j.key("type");
  j.string("perspective");
  j.key("perspective");
  j.open('{');
  j.key("yfov");
  j.number(camera.yfov);
  j.key("znear");
  j.number(camera.znear);
  j.key("zfar");
  j.number(camera.zfar);
  j.close('}');
  j.close('}');
  j.close(']');

  // Nodes: the instances, the camera, then one per light.
  size_t node_count = 0;
  j.key("nodes");
  j.open('[');
  for (const MeshInstance& inst : scene.instances) {
    j.open('{');
    j.key("name");
    j.string("instance " + std::to_string(node_count++));
    j.key("mesh");
    j.integer(inst.mesh);
    j.key("matrix");
    std::array<double, 16> m{};
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[static_cast<size_t>(4 * c + r)] = inst.object_to_world[c][r];
    j.numbers(m);
    j.close('}');
  }
  j.open('{');
  j.key("name");
  j.string("camera");
  j.key("camera");
  j.integer(0);
  j.key("matrix");
  std::array<double, 16> cm{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) cm[static_cast<size_t>(4 * c + r)] = camera.camera_to_world[c][r];
  j.numbers(cm);
  j.close('}');
  ++node_count;
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const Light& l = scene.lights[k];
    j.open('{');
    j.key("name");
    j.string("light node " + std::to_string(k));
    j.key("translation");
    j.numbers(std::array<double, 3>{l.position.x, l.position.y, l.position.z});
    if (l.type == LightType::Spot) {
      j.key("rotation");
      j.numbers(rotationFromMinusZ(l.direction));
    }
    j.key("extensions");
    j.open('{');
    j.key("KHR_lights_punctual");
    j.open('{');
    j.key("light");
    j.integer(static_cast<long long>(k));
    j.close('}');
    j.close('}');
    j.close('}');
    ++node_count;
  }
  j.close(']');
  j.key("scenes");
  j.open('[');
  j.open('{');
  j.key("name");
  j.string("many lights");
  j.key("nodes");
  j.open('[');
  for (size_t n = 0; n < node_count; ++n) j.integer(static_cast<long long>(n));
  j.close(']');
  j.key("extras");
  j.open('{');
  j.key("phong");
  j.open('{');
  j.key("ambient");
  j.numbers(std::array<double, 3>{scene.ambient.x, scene.ambient.y, scene.ambient.z});
  j.close('}');
  j.close('}');
  j.close('}');
  j.close(']');
  j.key("scene");
  j.integer(0);

  j.key("extensions");
  j.open('{');
  j.key("KHR_lights_punctual");
  j.open('{');
  j.key("lights");
  j.open('[');
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const Light& l = scene.lights[k];
    j.open('{');
    j.key("name");
    j.string("light " + std::to_string(k));
    j.key("type");
    j.string(l.type == LightType::Spot ? "spot" : "point");
    j.key("color");
    j.numbers(std::array<double, 3>{l.diffuse.x, l.diffuse.y, l.diffuse.z});
    j.key("intensity");
    j.number(1.0);
    j.key("range");
    j.number(l.range);
    if (l.type == LightType::Spot) {
      j.key("spot");
      j.open('{');
      j.key("innerConeAngle");
      j.number(l.inner_cone);
      j.key("outerConeAngle");
      j.number(l.outer_cone);
      j.close('}');
    }
    j.key("extras");
    j.open('{');
    j.key("phong");
    j.open('{');
    j.key("attenuation");
    j.numbers(std::array<double, 3>{l.attenuation.x, l.attenuation.y, l.attenuation.z});
    j.close('}');
    j.close('}');
    j.close('}');
  }
  j.close(']');
  j.close('}');
  j.close('}');
  j.close('}');
  return j.text() + "\n";
}

bool writeFile(const std::string& path, const std::string& a, const std::vector<unsigned char>& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(a.data(), static_cast<std::streamsize>(a.size()));
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return static_cast<bool>(out);
}

void put32(std::string& s, uint32_t v) {
  for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: tessera_many_lights_gltf LIGHTS OUT.gltf|OUT.glb [--compact]\n";
    return 2;
  }
  const int lights = std::atoi(argv[1]);
  const std::string out = argv[2];
  const bool compact = argc > 3 && std::strcmp(argv[3], "--compact") == 0;
  const bool glb = out.size() > 4 && out.compare(out.size() - 4, 4, ".glb") == 0;
  if (lights < 1) {
    std::cerr << "LIGHTS must be a positive count\n";
    return 2;
  }
  Scene scene = bench::fieldScene();
  bench::addFieldLights(scene, lights);
  std::vector<unsigned char> bin;
  if (!glb) {
    const std::string stem = std::filesystem::path(out).stem().string();
    const std::string bin_path =
        (std::filesystem::path(out).parent_path() / (stem + ".bin")).string();
    const std::string json = writeDocument(scene, stem + ".bin", compact, bin);
    if (!writeFile(out, json, {}) || !writeFile(bin_path, "", bin)) {
      std::cerr << "cannot write " << out << "\n";
      return 1;
    }
    return 0;
  }
  std::string json = writeDocument(scene, "", compact, bin);
  while (json.size() % 4 != 0) json += ' ';
  while (bin.size() % 4 != 0) bin.push_back(0);
  std::string header = "glTF";
  put32(header, 2);
  put32(header, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  put32(header, static_cast<uint32_t>(json.size()));
  header += "JSON";
  header += json;
  put32(header, static_cast<uint32_t>(bin.size()));
  header += std::string("BIN\0", 4);
  if (!writeFile(out, header, bin)) {
    std::cerr << "cannot write " << out << "\n";
    return 1;
  }
  return 0;
}
