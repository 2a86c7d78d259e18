// Nodes and KHR_lights_punctual lights read from the JSON text with the
// meaning tinygltf 2.7 gives them (ParseNode, ParseLight, ParseSpotLight,
// ParseExtensionsProperty, ParseJsonAsValue): see scene/gltf_fast_parse.h.
#include "scene/gltf_fast_parse.h"

#include <cstring>
#include <limits>
#include <string_view>

#include "scene/gltf_builder.h"  // finiteFloat
#include "scene/json_reader.h"

namespace tessera::gltf {
namespace {

using json::Number;
using json::Reader;

// Value trees deeper than this (in extras.phong only) go to tinygltf.
constexpr int kMaxValueDepth = 256;

// A number array as ParseNumberArrayProperty leaves it: the numbers up to
// the first element that is not one (all of them when `complete`).
struct NumberArray {
  bool present = false;  // the member exists and is an array
  bool complete = false;
  PoolRange range;
};

class RecordReader {
 public:
  RecordReader(Reader& r, GltfRecords& out) : r_(r), out_(out) {}

  bool nodes() {
    return r_.array([&] { return node(); });
  }
  bool lights() {
    return r_.array([&] { return light(); });
  }

 private:
  // Each key of interest once per object: nlohmann keeps the last of
  // duplicates, which tinygltf then reads; such a file goes to tinygltf.
  struct Seen {
    uint32_t bits = 0;
    bool first(uint32_t bit) {
      if (bits & bit) return false;
      bits |= bit;
      return true;
    }
  };

  bool isNumberStart(char c) const { return c == '-' || (c >= '0' && c <= '9'); }

  // ParseStringProperty: a string, else left as it was.
  bool string(std::string& out) {
    if (r_.peek() == '"') return r_.string(&out);
    return r_.skipValue();
  }

  // ParseIntegerProperty (GetInt): integer literals only, else left as it was.
  bool integer(int& out) {
    if (!isNumberStart(r_.peek())) return r_.skipValue();
    Number n;
    if (!r_.number(n)) return false;
    if (n.isInteger()) out = n.asInt();
    return true;
  }

  // ParseNumberProperty (GetNumber): any number, else left as it was.
  bool number(double& out) {
    if (!isNumberStart(r_.peek())) return r_.skipValue();
    Number n;
    if (!r_.number(n)) return false;
    out = n.asDouble();
    return true;
  }

  bool startRange(PoolRange& range, size_t pool_size) {
    if (pool_size >= std::numeric_limits<uint32_t>::max()) return false;
    range = PoolRange{static_cast<uint32_t>(pool_size), 0};
    return true;
  }

  // ParseNumberArrayProperty.
  bool numberArray(NumberArray& out) {
    if (r_.peek() != '[') return r_.skipValue();
    out.present = true;
    out.complete = true;
    if (!startRange(out.range, out_.numbers.size())) return false;
    return r_.array([&] {
      if (out.complete && isNumberStart(r_.peek())) {
        Number n;
        if (!r_.number(n)) return false;
        out_.numbers.push_back(n.asDouble());
        ++out.range.count;
        return true;
      }
      out.complete = false;
      return r_.skipValue();
    });
  }

  // ParseIntegerArrayProperty: the integers up to the first element that is
  // not an integer literal.
  bool integerArray(PoolRange& range) {
    if (r_.peek() != '[') return r_.skipValue();
    if (!startRange(range, out_.indices.size())) return false;
    bool complete = true;
    return r_.array([&] {
      if (complete && isNumberStart(r_.peek())) {
        Number n;
        if (!r_.number(n)) return false;
        if (n.isInteger()) {
          out_.indices.push_back(n.asInt());
          ++range.count;
        } else {
          complete = false;
        }
        return true;
      }
      complete = false;
      return r_.skipValue();
    });
  }

  // ParseJsonAsValue: nulls dropped from objects and arrays, an empty
  // object or array is null, integers as int.
  bool value(tinygltf::Value& out, int depth) {
    if (depth > kMaxValueDepth) return false;
    const char c = r_.peek();
    if (c == '{') {
      tinygltf::Value::Object object;
      const bool ok = r_.object([&](std::string_view key) {
        std::string name(key);  // the key's text is reused by the reader
        tinygltf::Value entry;
        if (!value(entry, depth + 1)) return false;
        // The last of duplicate keys wins in nlohmann; a null one then drops it.
        if (entry.Type() == tinygltf::NULL_TYPE)
          object.erase(name);
        else
          object.insert_or_assign(std::move(name), std::move(entry));
        return true;
      });
      if (!ok) return false;
      out = object.empty() ? tinygltf::Value() : tinygltf::Value(std::move(object));
      return true;
    }
    if (c == '[') {
      tinygltf::Value::Array array;
      const bool ok = r_.array([&] {
        tinygltf::Value entry;
        if (!value(entry, depth + 1)) return false;
        if (entry.Type() != tinygltf::NULL_TYPE) array.push_back(std::move(entry));
        return true;
      });
      if (!ok) return false;
      out = array.empty() ? tinygltf::Value() : tinygltf::Value(std::move(array));
      return true;
    }
    if (c == '"') {
      std::string s;
      if (!r_.string(&s)) return false;
      out = tinygltf::Value(std::move(s));
      return true;
    }
    if (c == 't' || c == 'f' || c == 'n') {
      char which = 0;
      if (!r_.literal(which)) return false;
      out = which == 'n' ? tinygltf::Value() : tinygltf::Value(which == 't');
      return true;
    }
    Number n;
    if (!r_.number(n)) return false;
    out = n.isInteger() ? tinygltf::Value(n.asInt()) : tinygltf::Value(n.real);
    return true;
  }

  // Whether tinygltf's Value of the value at the cursor is null (null, or an
  // object or array of such): such a member is dropped from its object.
  // Only for shapes that are rare where phong fields are read.
  bool nullAsValue(bool& is_null) {
    tinygltf::Value v;
    if (!value(v, 0)) return false;
    is_null = v.Type() == tinygltf::NULL_TYPE;
    return true;
  }

  // Value::GetNumberAsDouble of a number: integers become int first.
  static double valueNumber(const Number& n) {
    return n.isInteger() ? static_cast<double>(n.asInt()) : n.real;
  }

  // readTriple on the Value: an array of exactly 3 numbers once nulls are
  // dropped, each finite as a float.
  bool phongTriple(PhongTriple& out) {
    const char c = r_.peek();
    if (c == '[') {
      int count = 0;  // the elements the Value keeps
      bool numbers = true;
      double v[3] = {0.0, 0.0, 0.0};
      const bool ok = r_.array([&] {
        const char e = r_.peek();
        if (isNumberStart(e)) {
          Number n;
          if (!r_.number(n)) return false;
          if (count < 3) v[count] = valueNumber(n);
          ++count;
          return true;
        }
        if (e == '{' || e == '[') {
          bool is_null = false;
          if (!nullAsValue(is_null)) return false;
          if (!is_null) {
            ++count;
            numbers = false;
          }
          return true;
        }
        char which = 0;
        if (e == 'n') return r_.literal(which);  // null: dropped
        ++count;
        numbers = false;
        return r_.skipValue();
      });
      if (!ok) return false;
      if (count == 0) return true;  // an empty array is null: absent
      out.state = FieldState::Invalid;
      if (!numbers || count != 3) return true;
      for (int k = 0; k < 3; ++k) {
        if (!finiteFloat(v[k])) return true;
        out.value[k] = static_cast<float>(v[k]);
      }
      out.state = FieldState::Valid;
      return true;
    }
    return notThere(out.state);
  }

  // A member that is no array (for a triple) or no number (for
  // spotExponent): absent when its Value is null, else invalid.
  bool notThere(FieldState& state) {
    const char c = r_.peek();
    bool is_null = true;
    if (c == '{' || c == '[') {
      if (!nullAsValue(is_null)) return false;
    } else if (c == 'n') {
      char which = 0;
      if (!r_.literal(which)) return false;
    } else {
      is_null = false;
      if (!r_.skipValue()) return false;
    }
    if (!is_null) state = FieldState::Invalid;
    return true;
  }

  // readNumber on the Value.
  bool phongNumber(FieldState& state, double& out) {
    if (!isNumberStart(r_.peek())) return notThere(state);
    Number n;
    if (!r_.number(n)) return false;
    out = valueNumber(n);
    state = finiteFloat(out) ? FieldState::Valid : FieldState::Invalid;
    return true;
  }

  // A light's extras: only "phong" matters (phongObject). `has` tells
  // whether the light gets a LightPhong.
  bool lightExtras(LightPhong& out, bool& has) {
    if (r_.peek() != '{') return r_.skipValue();  // extras that are no object carry no phong
    Seen seen;
    return r_.object([&](std::string_view key) {
      if (key != "phong") return r_.skipValue();
      if (!seen.first(1)) return false;
      if (r_.peek() != '{') {
        // No object: an error, unless its Value is null and drops out.
        FieldState state = FieldState::Absent;
        if (!notThere(state)) return false;
        if (state == FieldState::Invalid) has = out.not_an_object = true;
        return true;
      }
      // An object. Left empty (nulls dropped) it would be absent, which
      // changes nothing either: no field is read from it.
      has = true;
      Seen fields;
      return r_.object([&](std::string_view name) {
        if (name == "ambient") return fields.first(1 << 0) && phongTriple(out.ambient);
        if (name == "diffuse") return fields.first(1 << 1) && phongTriple(out.diffuse);
        if (name == "specular") return fields.first(1 << 2) && phongTriple(out.specular);
        if (name == "attenuation") return fields.first(1 << 3) && phongTriple(out.attenuation);
        if (name == "spotExponent")
          return fields.first(1 << 4) && phongNumber(out.spot_exponent_state, out.spot_exponent);
        return r_.skipValue();
      });
    });
  }

  // A node's extensions: only KHR_lights_punctual.light is kept.
  bool nodeExtensions(NodeRecord& node) {
    if (r_.peek() != '{') return r_.skipValue();  // not an object: no extensions
    Seen seen;
    return r_.object([&](std::string_view key) {
      if (key != "KHR_lights_punctual") return r_.skipValue();
      if (!seen.first(1)) return false;
      if (r_.peek() != '{') return r_.skipValue();  // extensions that are not objects are dropped
      node.light_ref = LightRef::NotANumber;
      Seen seen_light;
      return r_.object([&](std::string_view name) {
        if (name != "light") return r_.skipValue();
        if (!seen_light.first(1)) return false;
        if (!isNumberStart(r_.peek())) return r_.skipValue();  // not a number
        Number n;
        if (!r_.number(n)) return false;
        node.light_ref = LightRef::Number;
        // As a Value: an int (wrapped to 32 bits) or a double.
        node.light = n.isInteger() ? static_cast<double>(n.asInt()) : n.real;
        return true;
      });
    });
  }

  // ParseNode; a node that is not an object fails the load in tinygltf.
  bool node() {
    if (r_.peek() != '{') return false;
    NodeRecord node;
    NumberArray matrix, translation, rotation, scale, weights;
    Seen seen;
    const bool ok = r_.object([&](std::string_view key) {
      if (key == "name") return seen.first(1 << 0) && string(node.name);
      if (key == "mesh") return seen.first(1 << 1) && integer(node.mesh);
      if (key == "camera") return seen.first(1 << 2) && integer(node.camera);
      if (key == "skin") return seen.first(1 << 3) && integer(node.skin);
      if (key == "matrix") return seen.first(1 << 4) && numberArray(matrix);
      if (key == "translation") return seen.first(1 << 5) && numberArray(translation);
      if (key == "rotation") return seen.first(1 << 6) && numberArray(rotation);
      if (key == "scale") return seen.first(1 << 7) && numberArray(scale);
      if (key == "weights") return seen.first(1 << 8) && numberArray(weights);
      if (key == "children") return seen.first(1 << 9) && integerArray(node.children);
      if (key == "extensions") return seen.first(1 << 10) && nodeExtensions(node);
      return r_.skipValue();  // extras and the rest: checked, not kept
    });
    if (!ok) return false;
    // A complete matrix excludes translation, rotation and scale; an
    // incomplete one keeps its leading numbers and they are read as well.
    node.matrix = matrix.range;
    if (!(matrix.present && matrix.complete)) {
      node.translation = translation.range;
      node.rotation = rotation.range;
      node.scale = scale.range;
    }
    node.weights = weights.range;
    out_.nodes.push_back(std::move(node));
    return true;
  }

  // ParseSpotLight's two numbers; the rest of "spot" is checked, not kept.
  bool spot(LightRecord& light) {
    Seen seen;
    return r_.object([&](std::string_view key) {
      if (key == "innerConeAngle") return seen.first(1) && number(light.inner_cone);
      if (key == "outerConeAngle") return seen.first(2) && number(light.outer_cone);
      return r_.skipValue();
    });
  }

  // ParseLight. tinygltf fails the load for a light that is not an object,
  // has no string "type", or is a spot without a "spot" object.
  bool light() {
    if (r_.peek() != '{') return false;
    LightRecord light;
    LightRecord spot_values;  // its cone angles, kept for a spot only
    bool has_type = false, spot_object = false;
    NumberArray color;
    LightPhong phong;
    bool has_phong = false;
    Seen seen;
    const bool ok = r_.object([&](std::string_view key) {
      if (key == "type") {
        if (!seen.first(1 << 0)) return false;
        if (r_.peek() != '"') return r_.skipValue();
        has_type = true;
        return r_.string(&light.type);
      }
      if (key == "spot") {
        if (!seen.first(1 << 1)) return false;
        if (r_.peek() != '{') return r_.skipValue();
        spot_object = true;
        return spot(spot_values);
      }
      if (key == "name") return seen.first(1 << 2) && string(light.name);
      if (key == "color") return seen.first(1 << 3) && numberArray(color);
      if (key == "range") return seen.first(1 << 4) && number(light.range);
      if (key == "intensity") return seen.first(1 << 5) && number(light.intensity);
      if (key == "extras") return seen.first(1 << 6) && lightExtras(phong, has_phong);
      return r_.skipValue();
    });
    if (!ok || !has_type) return false;
    if (light.type == "spot") {
      if (!spot_object) return false;
      light.inner_cone = spot_values.inner_cone;
      light.outer_cone = spot_values.outer_cone;
    }
    light.color = color.range;
    if (has_phong) {
      light.phong = static_cast<int32_t>(out_.phongs.size());
      out_.phongs.push_back(phong);
    }
    out_.lights.push_back(std::move(light));
    return true;
  }

  Reader& r_;
  GltfRecords& out_;
};

}  // namespace

bool readNodesAndLights(const char* text, size_t size, FastParse& out) {
  // nlohmann skips a UTF-8 byte order mark at the start.
  const size_t bom = size >= 3 && std::memcmp(text, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
  Reader r(text + bom, text + size);
  RecordReader records(r, out.records);
  auto offset = [&] { return static_cast<size_t>(r.pos() - text); };
  bool seen_nodes = false, seen_extensions = false;

  // Where tinygltf finds the lights: extensions.KHR_lights_punctual.lights,
  // an array (anything else there holds no lights).
  auto rootExtensions = [&] {
    if (r.peek() != '{') return r.skipValueLoosely();
    bool seen_khr = false;
    return r.object([&](std::string_view key) {
      if (key != "KHR_lights_punctual") return r.skipValueLoosely();
      if (seen_khr) return false;
      seen_khr = true;
      if (r.peek() != '{') return r.skipValueLoosely();
      bool seen_lights = false;
      return r.object([&](std::string_view name) {
        if (name != "lights") return r.skipValueLoosely();
        if (seen_lights) return false;
        seen_lights = true;
        if (r.peek() != '[') return r.skipValueLoosely();
        const size_t begin = offset();
        if (!records.lights()) return false;
        out.cuts.push_back({begin, offset()});
        out.has_lights = true;
        return true;
      });
    });
  };

  const bool ok = r.object([&](std::string_view key) {
    if (key == "nodes") {
      if (seen_nodes) return false;
      seen_nodes = true;
      if (r.peek() != '[') return r.skipValueLoosely();  // tinygltf reads no nodes from it
      const size_t begin = offset();
      if (!records.nodes()) return false;
      out.cuts.push_back({begin, offset()});
      out.has_nodes = true;
      return true;
    }
    if (key == "extensions") {
      if (seen_extensions) return false;
      seen_extensions = true;
      return rootExtensions();
    }
    return r.skipValueLoosely();  // parsed by tinygltf
  });
  r.skipSpace();
  return ok && r.atEnd() && !out.cuts.empty();
}

std::string reducedText(const char* text, size_t size, const std::vector<TextRange>& cuts,
                        size_t pad) {
  std::string reduced;
  size_t kept = size + pad;
  for (const TextRange& c : cuts) kept -= c.end - c.begin - 2;
  reduced.reserve(kept);
  size_t from = 0;
  for (const TextRange& c : cuts) {
    reduced.append(text + from, c.begin - from);
    reduced += "[]";
    from = c.end;
  }
  reduced.append(text + from, size - from);
  reduced.append(pad, ' ');
  return reduced;
}

}  // namespace tessera::gltf
