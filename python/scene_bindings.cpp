// tessera.load, tessera.Scene and the scene's cameras, lights and materials.
//
// A Light, Camera or Material is either free-standing (it owns its value,
// e.g. tessera.Light(kind="point")) or an element of a scene
// (scene.lights[3]): then it refers to the scene by shared pointer and an
// index, reads and writes the scene's own element, and raises IndexError
// once that element is gone. Nothing in Python points into a C++ vector
// that could move.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <shared_mutex>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <tessera/animation.h>
#include <tessera/gltf.h>

#include "common.h"

namespace tpy {
namespace {

using tessera::Camera;
using tessera::Light;
using tessera::LightType;
using tessera::Material;
using tessera::Vec3;

constexpr size_t kActiveCamera = std::numeric_limits<size_t>::max();

template <class T>
std::vector<T>& elements(tessera::Scene& s);
template <>
std::vector<Light>& elements<Light>(tessera::Scene& s) { return s.lights; }
template <>
std::vector<Material>& elements<Material>(tessera::Scene& s) { return s.materials; }
template <>
std::vector<Camera>& elements<Camera>(tessera::Scene& s) { return s.cameras; }

template <class T>
const char* listName();
template <>
const char* listName<Light>() { return "lights"; }
template <>
const char* listName<Material>() { return "materials"; }
template <>
const char* listName<Camera>() { return "cameras"; }

// A free-standing value or a scene's element (see the top of the file).
template <class T>
struct Element {
  SceneRef holder;  // null: free-standing
  size_t index = 0;  // into the scene's list; kActiveCamera: scene.camera
  std::shared_ptr<T> own;

  static Element standalone(T value) { return Element{nullptr, 0, std::make_shared<T>(std::move(value))}; }

  T& ref() const {
    if (!holder) return *own;
    if constexpr (std::is_same_v<T, Camera>) {
      if (index == kActiveCamera) {
        if (!holder->scene.camera) throw py::index_error("the scene no longer has a camera");
        return *holder->scene.camera;
      }
    }
    std::vector<T>& v = elements<T>(holder->scene);
    if (index >= v.size())
      throw py::index_error(std::string("scene.") + listName<T>() + "[" + std::to_string(index) +
                            "] no longer exists");
    return v[index];
  }
  const T& get() const { return ref(); }
  // Held while reading the scene's camera: a render with a camera of its
  // own swaps it for the render's duration (render_bindings.cpp).
  std::shared_lock<std::shared_mutex> readLock() const {
    if constexpr (std::is_same_v<T, Camera>) {
      if (holder && index == kActiveCamera) return std::shared_lock<std::shared_mutex>(holder->camera_mutex);
    }
    return {};
  }
  T value() const {
    auto lock = readLock();
    return ref();
  }
  T& edit() const {
    if (holder) holder->checkEditable();
    return ref();
  }
};

using PyLight = Element<Light>;
using PyCamera = Element<Camera>;
using PyMaterial = Element<Material>;

// ---- names of enums ----

const char* lightKindName(LightType t) {
  switch (t) {
    case LightType::Ambient: return "ambient";
    case LightType::Distant: return "distant";
    case LightType::Point: return "point";
    case LightType::Spot: return "spot";
  }
  return "?";
}

LightType parseLightKind(const std::string& name, bool allow_ambient) {
  if (name == "point") return LightType::Point;
  if (name == "spot") return LightType::Spot;
  if (name == "distant" || name == "directional") return LightType::Distant;
  if (allow_ambient && name == "ambient") return LightType::Ambient;
  usage("unknown light kind '" + name + "' (expected point, spot or distant" +
        (allow_ambient ? std::string(" or ambient") : std::string()) + ")");
}

const char* alphaModeName(tessera::AlphaMode m) {
  switch (m) {
    case tessera::AlphaMode::Opaque: return "opaque";
    case tessera::AlphaMode::Mask: return "mask";
    case tessera::AlphaMode::Blend: return "blend";
  }
  return "?";
}

constexpr float kHalfPi = 0.5f * tessera::kPi;

void checkCone(float angle, const char* what) {
  if (!(angle >= 0.0f && angle <= kHalfPi)) usage(std::string(what) + " must be in [0, pi/2] radians");
}

void checkAttenuation(const Vec3& a, const char* what) {
  if (a.x < 0.0f || a.y < 0.0f || a.z < 0.0f || tessera::maxComponent(a) <= 0.0f)
    usage(std::string(what) + " must be 3 numbers >= 0, not all zero");
}

float positiveRange(const py::handle& v, const char* what) {
  double x = 0.0;
  try {
    x = v.cast<double>();
  } catch (const py::cast_error&) {
    usage(std::string(what) + " expects a number");
  }
  if (!(x > 0.0)) usage(std::string(what) + " must be > 0 (math.inf: no range)");
  return float(x);
}

// ---- the element classes ----

template <class T, class Get, class Set>
void property(py::class_<Element<T>>& c, const char* name, Get get, Set set, const char* doc) {
  c.def_property(
      name,
      [get](const Element<T>& e) {
        auto lock = e.readLock();
        return get(e.get());
      },
      [set](const Element<T>& e, const py::object& v) { set(e.edit(), v); }, doc);
}

template <class T>
void commonElementMethods(py::class_<Element<T>>& c) {
  c.def("copy", [](const Element<T>& e) { return Element<T>::standalone(e.value()); },
        "A free-standing copy (edits to it do not reach any scene).");
  c.def_property_readonly(
      "in_scene", [](const Element<T>& e) { return bool(e.holder); },
      "True when this object is an element of a scene (edits change the scene).");
  c.def("__copy__", [](const Element<T>& e) { return Element<T>::standalone(e.value()); });
  c.def("__deepcopy__",
        [](const Element<T>& e, py::dict) { return Element<T>::standalone(e.value()); });
}

// kwargs become attribute assignments, so a constructor takes every property.
template <class T>
Element<T> construct(T value, const py::kwargs& kwargs) {
  Element<T> e = Element<T>::standalone(std::move(value));
  py::object self = py::cast(e);
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (!py::hasattr(self, key.c_str()))
      usage("unknown keyword argument '" + key + "'");
    py::setattr(self, item.first, item.second);
  }
  return e;
}

void bindLight(py::module_& m) {
  py::class_<PyLight> c(m, "Light",
                        "A light (docs/shading-model.md): three RGB colours, ambient, diffuse and\n"
                        "specular, plus what its kind needs. Kinds: 'point' (position,\n"
                        "attenuation, range), 'spot' (also direction and cones), 'distant'\n"
                        "(direction), 'ambient' (adds its ambient colour everywhere).\n"
                        "\n"
                        "    tessera.Light(kind=\"spot\", position=(0, 3, 0), direction=(0, -1, 0),\n"
                        "                  diffuse=(1, 1, 1), outer_cone=0.5)\n"
                        "\n"
                        "Every property is a keyword of the constructor. A light taken from\n"
                        "scene.lights edits the scene's light; scene.lights.append(light) copies.\n"
                        "The defaults are the C++ Light's: attenuation (1, 0, 0), no range.");
  c.def(py::init([](const std::string& kind, const py::kwargs& kwargs) {
          Light l;
          l.type = parseLightKind(kind, true);
          return construct(std::move(l), kwargs);
        }),
        py::arg("kind") = "point");
  property(
      c, "kind", [](const Light& l) { return lightKindName(l.type); },
      [](Light& l, const py::object& v) { l.type = parseLightKind(v.cast<std::string>(), true); },
      "'point', 'spot', 'distant' or 'ambient'.");
  property(
      c, "name", [](const Light& l) { return l.name; },
      [](Light& l, const py::object& v) { l.name = v.cast<std::string>(); }, "The light's name.");
  property(
      c, "ambient", [](const Light& l) { return fromVec3(l.ambient); },
      [](Light& l, const py::object& v) { l.ambient = toVec3(v, "ambient"); }, "La, linear RGB.");
  property(
      c, "diffuse", [](const Light& l) { return fromVec3(l.diffuse); },
      [](Light& l, const py::object& v) { l.diffuse = toVec3(v, "diffuse"); }, "Ld, linear RGB.");
  property(
      c, "specular", [](const Light& l) { return fromVec3(l.specular); },
      [](Light& l, const py::object& v) { l.specular = toVec3(v, "specular"); },
      "Ls, linear RGB.");
  property(
      c, "position", [](const Light& l) { return fromVec3(l.position); },
      [](Light& l, const py::object& v) { l.position = toVec3(v, "position"); },
      "World-space position (point, spot).");
  property(
      c, "direction", [](const Light& l) { return fromVec3(l.direction); },
      [](Light& l, const py::object& v) {
        const Vec3 d = toVec3(v, "direction");
        if (glm::dot(d, d) <= 0.0f) usage("direction must not be zero");
        l.direction = glm::normalize(d);
      },
      "Unit direction the light travels (spot, distant); normalized when set.");
  property(
      c, "attenuation", [](const Light& l) { return fromVec3(l.attenuation); },
      [](Light& l, const py::object& v) {
        const Vec3 a = toVec3(v, "attenuation");
        checkAttenuation(a, "attenuation");
        l.attenuation = a;
      },
      "(a, b, c) of 1 / (a + b d + c d^2) (point, spot).");
  property(
      c, "range", [](const Light& l) { return l.range; },
      [](Light& l, const py::object& v) { l.range = positiveRange(v, "range"); },
      "Distance beyond which the light does not reach; math.inf for none.");
  property(
      c, "inner_cone", [](const Light& l) { return l.inner_cone; },
      [](Light& l, const py::object& v) {
        l.inner_cone = finiteFloat(v, "inner_cone");
        checkCone(l.inner_cone, "inner_cone");
      },
      "Spot: radians off the axis at full intensity, in [0, pi/2].");
  property(
      c, "outer_cone", [](const Light& l) { return l.outer_cone; },
      [](Light& l, const py::object& v) {
        l.outer_cone = finiteFloat(v, "outer_cone");
        checkCone(l.outer_cone, "outer_cone");
      },
      "Spot: radians off the axis where the light ends, in [0, pi/2].");
  property(
      c, "spot_exponent", [](const Light& l) { return l.spot_exponent; },
      [](Light& l, const py::object& v) {
        const float e = finiteFloat(v, "spot_exponent");
        if (e < 0.0f) usage("spot_exponent must be >= 0");
        l.spot_exponent = e;
      },
      "Spot: exponent e of the spot factor.");
  commonElementMethods(c);
  c.def("__repr__", [](const PyLight& e) {
    const Light& l = e.get();
    return "<tessera.Light " + std::string(lightKindName(l.type)) +
           (l.name.empty() ? std::string() : " '" + l.name + "'") + ">";
  });
}

void bindCamera(py::module_& m) {
  py::class_<PyCamera> c(
      m, "Camera",
      "A camera as glTF describes it: perspective (yfov, optional aspect_ratio,\n"
      "znear, zfar) or orthographic (xmag, ymag, znear, zfar), placed by\n"
      "camera_to_world (4x4, the camera looks down its local -Z). The image's\n"
      "aspect always wins over aspect_ratio (docs/scene-conventions.md).\n"
      "\n"
      "    cam = tessera.Camera.look_at(eye=(0, 2, 6), target=(0, 1, 0))\n"
      "    scene.camera = cam               # or renderer.render(scene, camera=cam)\n"
      "\n"
      "scene.camera is the camera a render uses; scene.cameras the file's cameras.");
  c.def(py::init([](const py::kwargs& kwargs) { return construct(Camera{}, kwargs); }));
  c.def_static(
      "look_at",
      [](const py::object& eye, const py::object& target, const py::object& up, double yfov,
         double znear, const py::object& zfar) {
        const Vec3 e = toVec3(eye, "eye"), t = toVec3(target, "target"), u = toVec3(up, "up");
        const Vec3 back = e - t;
        if (glm::dot(back, back) <= 0.0f) usage("look_at: eye and target are the same point");
        const Vec3 z = glm::normalize(back);
        const Vec3 xr = glm::cross(u, z);
        if (glm::dot(xr, xr) <= 0.0f) usage("look_at: up is parallel to the view direction");
        const Vec3 x = glm::normalize(xr);
        const Vec3 y = glm::cross(z, x);
        Camera cam;
        cam.camera_to_world = tessera::Mat4(tessera::Vec4(x, 0), tessera::Vec4(y, 0),
                                            tessera::Vec4(z, 0), tessera::Vec4(e, 1));
        py::object self = py::cast(PyCamera::standalone(cam));
        py::setattr(self, "yfov", py::float_(yfov));
        py::setattr(self, "znear", py::float_(znear));
        if (!zfar.is_none()) py::setattr(self, "zfar", zfar);
        return self.cast<PyCamera>();
      },
      py::arg("eye"), py::arg("target"), py::arg("up") = py::make_tuple(0.0, 1.0, 0.0),
      py::arg("yfov") = 0.7853981634, py::arg("znear") = 0.1, py::arg("zfar") = py::none(),
      "A perspective camera at `eye` looking at `target` (yfov in radians; zfar None:\n"
      "the infinite projection).");
  property(
      c, "name", [](const Camera& k) { return k.name; },
      [](Camera& k, const py::object& v) { k.name = v.cast<std::string>(); }, "The camera's name.");
  property(
      c, "projection",
      [](const Camera& k) {
        return k.projection == tessera::ProjectionType::Perspective ? "perspective" : "orthographic";
      },
      [](Camera& k, const py::object& v) {
        const std::string s = v.cast<std::string>();
        if (s == "perspective") {
          k.projection = tessera::ProjectionType::Perspective;
        } else if (s == "orthographic") {
          k.projection = tessera::ProjectionType::Orthographic;
        } else {
          usage("unknown projection '" + s + "' (expected perspective or orthographic)");
        }
      },
      "'perspective' or 'orthographic'.");
  property(
      c, "yfov", [](const Camera& k) { return k.yfov; },
      [](Camera& k, const py::object& v) {
        const float f = finiteFloat(v, "yfov");
        if (!(f > 0.0f && f < tessera::kPi)) usage("yfov must be in (0, pi) radians");
        k.yfov = f;
      },
      "Vertical field of view in radians (perspective).");
  property(
      c, "aspect_ratio",
      [](const Camera& k) -> py::object {
        return k.aspect_ratio ? py::object(py::float_(*k.aspect_ratio)) : py::object(py::none());
      },
      [](Camera& k, const py::object& v) {
        if (v.is_none()) {
          k.aspect_ratio.reset();
          return;
        }
        const float a = finiteFloat(v, "aspect_ratio");
        if (!(a > 0.0f)) usage("aspect_ratio must be > 0");
        k.aspect_ratio = a;
      },
      "width / height from the file, or None; only picks the image size when one\n"
      "of width and height is given.");
  property(
      c, "xmag", [](const Camera& k) { return k.xmag; },
      [](Camera& k, const py::object& v) {
        const float f = finiteFloat(v, "xmag");
        if (!(f > 0.0f)) usage("xmag must be > 0");
        k.xmag = f;
      },
      "Half width (orthographic).");
  property(
      c, "ymag", [](const Camera& k) { return k.ymag; },
      [](Camera& k, const py::object& v) {
        const float f = finiteFloat(v, "ymag");
        if (!(f > 0.0f)) usage("ymag must be > 0");
        k.ymag = f;
      },
      "Half height (orthographic).");
  property(
      c, "znear", [](const Camera& k) { return k.znear; },
      [](Camera& k, const py::object& v) {
        const float f = finiteFloat(v, "znear");
        if (!(f > 0.0f) || !(f < k.zfar)) usage("znear must be > 0 and < zfar");
        k.znear = f;
      },
      "Near plane distance, > 0.");
  property(
      c, "zfar", [](const Camera& k) { return k.zfar; },
      [](Camera& k, const py::object& v) {
        const float f = positiveRange(v, "zfar");
        if (!(f > k.znear)) usage("zfar must be > znear");
        k.zfar = f;
      },
      "Far plane distance; math.inf for the infinite projection.");
  property(
      c, "camera_to_world", [](const Camera& k) { return fromMat4(k.camera_to_world); },
      [](Camera& k, const py::object& v) { k.camera_to_world = toMat4(v, "camera_to_world"); },
      "The camera node's world matrix, 4x4 float32 with m[row, col] (a copy; assign\n"
      "a new matrix to change it). No scale expected.");
  c.def_property_readonly(
      "eye", [](const PyCamera& e) { return fromVec3(e.value().eye()); }, "World-space position.");
  c.def_property_readonly(
      "forward", [](const PyCamera& e) { return fromVec3(e.value().forward()); },
      "Unit view direction (-Z of camera_to_world).");
  c.def_property_readonly(
      "up", [](const PyCamera& e) { return fromVec3(e.value().up()); }, "Unit up (+Y).");
  c.def_property_readonly(
      "right", [](const PyCamera& e) { return fromVec3(e.value().right()); }, "Unit right (+X).");
  commonElementMethods(c);
  c.def("__repr__", [](const PyCamera& e) {
    const Camera k = e.value();
    return "<tessera.Camera " +
           std::string(k.projection == tessera::ProjectionType::Perspective ? "perspective"
                                                                             : "orthographic") +
           (k.name.empty() ? std::string() : " '" + k.name + "'") + ">";
  });
}

void bindMaterial(py::module_& m) {
  py::class_<PyMaterial> c(
      m, "Material",
      "A surface's Phong coefficients (docs/shading-model.md): ambient (ka), diffuse\n"
      "(kd), specular (ks), emission (ke), shininess, and the glTF inputs they may\n"
      "come from. Setting ambient, diffuse, specular, emission or shininess fixes\n"
      "that coefficient: a textured material then keeps the value set instead of\n"
      "re-deriving it per pixel from the textures (as extras.phong does).");
  c.def(py::init([](const py::kwargs& kwargs) { return construct(Material{}, kwargs); }));
  property(
      c, "name", [](const Material& x) { return x.name; },
      [](Material& x, const py::object& v) { x.name = v.cast<std::string>(); },
      "The material's name.");
  property(
      c, "ambient", [](const Material& x) { return fromVec3(x.ambient); },
      [](Material& x, const py::object& v) {
        x.ambient = toVec3(v, "ambient");
        x.phong_fixed |= tessera::kPhongAmbient;
      },
      "ka, linear RGB.");
  property(
      c, "diffuse", [](const Material& x) { return fromVec3(x.diffuse); },
      [](Material& x, const py::object& v) {
        x.diffuse = toVec3(v, "diffuse");
        x.phong_fixed |= tessera::kPhongDiffuse;
      },
      "kd, linear RGB (the albedo AOV).");
  property(
      c, "specular", [](const Material& x) { return fromVec3(x.specular); },
      [](Material& x, const py::object& v) {
        x.specular = toVec3(v, "specular");
        x.phong_fixed |= tessera::kPhongSpecular;
      },
      "ks, linear RGB.");
  property(
      c, "emission", [](const Material& x) { return fromVec3(x.emission); },
      [](Material& x, const py::object& v) {
        x.emission = toVec3(v, "emission");
        x.phong_fixed |= tessera::kPhongEmission;
      },
      "ke, linear RGB.");
  property(
      c, "shininess", [](const Material& x) { return x.shininess; },
      [](Material& x, const py::object& v) {
        const float s = finiteFloat(v, "shininess");
        if (s < 0.0f) usage("shininess must be >= 0");
        x.shininess = s;
        x.phong_fixed |= tessera::kPhongShininess;
      },
      "The Phong exponent alpha, >= 0.");
  property(
      c, "double_sided", [](const Material& x) { return x.double_sided; },
      [](Material& x, const py::object& v) { x.double_sided = v.cast<bool>(); },
      "False: back faces are culled; True: lit on both sides.");
  property(
      c, "alpha_mode", [](const Material& x) { return alphaModeName(x.alpha_mode); },
      [](Material& x, const py::object& v) {
        const std::string s = v.cast<std::string>();
        if (s == "opaque") {
          x.alpha_mode = tessera::AlphaMode::Opaque;
        } else if (s == "mask") {
          x.alpha_mode = tessera::AlphaMode::Mask;
        } else if (s == "blend") {
          x.alpha_mode = tessera::AlphaMode::Blend;
        } else {
          usage("unknown alpha mode '" + s + "' (expected opaque, mask or blend)");
        }
      },
      "'opaque', 'mask' or 'blend' (glTF alphaMode).");
  property(
      c, "alpha_cutoff", [](const Material& x) { return x.alpha_cutoff; },
      [](Material& x, const py::object& v) { x.alpha_cutoff = finiteFloat(v, "alpha_cutoff"); },
      "glTF alphaCutoff (mask).");
  property(
      c, "base_color", [](const Material& x) { return fromVec4(x.base_color); },
      [](Material& x, const py::object& v) { x.base_color = toVec4(v, "base_color"); },
      "glTF baseColorFactor, linear RGBA.");
  property(
      c, "metallic", [](const Material& x) { return x.metallic; },
      [](Material& x, const py::object& v) { x.metallic = finiteFloat(v, "metallic"); },
      "glTF metallicFactor.");
  property(
      c, "roughness", [](const Material& x) { return x.roughness; },
      [](Material& x, const py::object& v) { x.roughness = finiteFloat(v, "roughness"); },
      "glTF roughnessFactor.");
  c.def_property_readonly(
      "textured", [](const PyMaterial& e) { return e.get().textured(); },
      "True when the material samples any texture.");
  commonElementMethods(c);
  c.def("__repr__", [](const PyMaterial& e) {
    const Material& x = e.get();
    return "<tessera.Material" + (x.name.empty() ? std::string() : " '" + x.name + "'") + ">";
  });
}

// ---- the scene's lists ----

template <class T>
struct ElementList {
  SceneRef holder;
  std::vector<T>& vec() const { return elements<T>(holder->scene); }
  size_t normalize(py::ssize_t i) const {
    const py::ssize_t n = py::ssize_t(vec().size());
    if (i < 0) i += n;
    if (i < 0 || i >= n) throw py::index_error(std::string(listName<T>()) + " index out of range");
    return size_t(i);
  }
};

template <class T>
struct ElementIterator {
  SceneRef holder;
  size_t i;
  Element<T> operator*() const { return Element<T>{holder, i, nullptr}; }
  ElementIterator& operator++() {
    ++i;
    return *this;
  }
  bool operator==(const ElementIterator& o) const {
    // The list may shrink while it is iterated: stop at its current end.
    const size_t n = elements<T>(holder->scene).size();
    return std::min(i, n) == std::min(o.i, n);
  }
};

template <class T>
void bindList(py::module_& m, const char* name, const char* doc, bool removable) {
  using L = ElementList<T>;
  py::class_<L> c(m, name, doc);
  c.def("__len__", [](const L& l) { return l.vec().size(); });
  c.def("__getitem__", [](const L& l, py::ssize_t i) { return Element<T>{l.holder, l.normalize(i), nullptr}; },
        "The scene's element i (edits change the scene).");
  c.def("__setitem__",
        [](const L& l, py::ssize_t i, const Element<T>& value) {
          const T copy = value.value();
          l.holder->checkEditable();
          l.vec()[l.normalize(i)] = copy;
        },
        "Replaces element i by a copy of the value.");
  c.def("append",
        [](const L& l, const Element<T>& value) {
          const T copy = value.value();
          l.holder->checkEditable();
          l.vec().push_back(copy);
          if constexpr (std::is_same_v<T, Camera>) l.holder->scene.camera_indices.push_back(-1);
        },
        "Appends a copy of the value.");
  c.def("__iter__",
        [](const L& l) {
          return py::make_iterator<py::return_value_policy::move>(
              ElementIterator<T>{l.holder, 0}, ElementIterator<T>{l.holder, l.vec().size()});
        },
        py::keep_alive<0, 1>());
  if (removable) {
    c.def("__delitem__", [](const L& l, py::ssize_t i) {
      const size_t k = l.normalize(i);
      l.holder->checkEditable();
      l.vec().erase(l.vec().begin() + std::ptrdiff_t(k));
      if constexpr (std::is_same_v<T, Camera>) {
        auto& idx = l.holder->scene.camera_indices;
        if (k < idx.size()) idx.erase(idx.begin() + std::ptrdiff_t(k));
      }
    }, "Removes element i (the elements after it move down by one).");
    c.def("clear", [](const L& l) {
      l.holder->checkEditable();
      l.vec().clear();
      if constexpr (std::is_same_v<T, Camera>) l.holder->scene.camera_indices.clear();
    }, "Removes every element.");
  }
  c.def("__repr__", [name](const L& l) {
    return "<tessera." + std::string(name) + " of " + std::to_string(l.vec().size()) + ">";
  });
}

// ---- Scene.add_lights: many lights from NumPy arrays ----

// One argument of add_lights as float32: `comps` floats per light, either
// one row per light (stride comps) or one row for all (stride 0).
struct Column {
  py::array_t<float, py::array::c_style | py::array::forcecast> array;
  const float* data = nullptr;
  size_t stride = 0;
  bool given = false;
  const float* row(size_t i) const { return data + i * stride; }
};

py::array floatArray(const py::object& value, const char* what) {
  py::array a;
  try {
    a = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) usage(std::string(what) + " must be a NumPy array (or a sequence of numbers)");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    usage(std::string(what) + " must hold numbers (float or int), not dtype " +
          py::str(a.dtype()).cast<std::string>());
  return a;
}

// n lights; comps 3 (N x 3 or 3) or 1 (N or a scalar). Every value finite,
// except +inf where allow_inf.
Column column(const py::object& value, const char* what, size_t n, int comps, bool allow_inf) {
  Column c;
  if (value.is_none()) return c;
  py::array a = floatArray(value, what);
  const bool per_light = comps == 3 ? (a.ndim() == 2 && size_t(a.shape(0)) == n && a.shape(1) == 3)
                                    : (a.ndim() == 1 && size_t(a.shape(0)) == n);
  const bool shared = comps == 3 ? (a.ndim() == 1 && a.shape(0) == 3) : a.ndim() == 0;
  if (!per_light && !shared) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    shape += a.ndim() == 1 ? ",)" : ")";
    usage(std::string(what) + " has shape " + shape + "; expected " +
          (comps == 3 ? "(" + std::to_string(n) + ", 3) or (3,)"
                      : "(" + std::to_string(n) + ",) or a scalar"));
  }
  c.array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);  // float64 -> float32 as C++ casts
  if (!c.array) throw py::error_already_set();
  c.data = c.array.data();
  c.stride = per_light ? size_t(comps) : 0;
  c.given = true;
  const size_t count = per_light ? n * size_t(comps) : size_t(comps);
  for (size_t i = 0; i < count; ++i) {
    const float x = c.data[i];
    if (std::isfinite(x) || (allow_inf && x == tessera::kInfinity)) continue;
    const size_t light = per_light ? i / size_t(comps) : 0;
    usage(std::string(what) + (per_light ? "[" + std::to_string(light) + "]" : std::string()) +
          " is not finite (" + std::to_string(x) + ")" + (allow_inf ? "; only +inf is allowed" : ""));
  }
  return c;
}

py::object addLights(const SceneRef& holder, const std::string& kind_name,
                    const py::object& positions, const py::object& colours,
                    const py::object& directions, const py::object& intensities,
                    const py::object& ambient, const py::object& diffuse,
                    const py::object& specular, const py::object& attenuation,
                    const py::object& ranges, const py::object& inner_cones,
                    const py::object& outer_cones, const py::object& spot_exponents) {
  const LightType kind = parseLightKind(kind_name, false);
  const bool placed = kind != LightType::Distant;
  const bool aimed = kind != LightType::Point;
  const py::object& counted = placed ? positions : directions;
  const char* counted_name = placed ? "positions" : "directions";
  if (counted.is_none())
    usage(kind_name + " lights need " + counted_name + " (an N x 3 array)");
  if (aimed && directions.is_none())
    usage(kind_name + " lights need directions (an N x 3 array)");
  if (!placed && !positions.is_none()) usage("distant lights have no positions");
  if (!aimed && !directions.is_none()) usage("point lights have no directions");
  if (!placed && !ranges.is_none()) usage("distant lights have no ranges");
  if (kind != LightType::Spot && (!inner_cones.is_none() || !outer_cones.is_none()))
    usage("only spot lights have cones");
  py::array counted_array = floatArray(counted, counted_name);
  if (counted_array.ndim() != 2 || counted_array.shape(1) != 3)
    usage(std::string(counted_name) + " must be an N x 3 array");
  const size_t n = size_t(counted_array.shape(0));

  const Column pos = column(positions, "positions", n, 3, false);
  const Column dir = column(directions, "directions", n, 3, false);
  const Column col = column(colours, "colours", n, 3, false);
  const Column inten = column(intensities, "intensities", n, 1, false);
  const Column amb = column(ambient, "ambient", n, 3, false);
  const Column dif = column(diffuse, "diffuse", n, 3, false);
  const Column spe = column(specular, "specular", n, 3, false);
  const Column att = column(attenuation, "attenuation", n, 3, false);
  const Column rng = column(ranges, "ranges", n, 1, true);
  const Column inner = column(inner_cones, "inner_cones", n, 1, false);
  const Column outer = column(outer_cones, "outer_cones", n, 1, false);
  const Column expo = column(spot_exponents, "spot_exponents", n, 1, false);

  // Every check before the first light is added: all or nothing.
  auto rowError = [&](const char* what, size_t i, const char* problem) {
    usage(std::string(what) + "[" + std::to_string(i) + "] " + problem);
  };
  // Shared rows (stride 0) need checking once.
  const bool any_per_light = dir.stride || inten.stride || att.stride || rng.stride ||
                             inner.stride || outer.stride || expo.stride;
  const size_t rows_to_check = any_per_light ? n : std::min<size_t>(n, 1);
  for (size_t i = 0; i < rows_to_check; ++i) {
    if (dir.given) {
      const float* d = dir.row(i);
      if (d[0] == 0.0f && d[1] == 0.0f && d[2] == 0.0f) rowError("directions", i, "is zero");
    }
    if (inten.given && *inten.row(i) < 0.0f) rowError("intensities", i, "must be >= 0");
    if (att.given) {
      const float* a = att.row(i);
      if (a[0] < 0.0f || a[1] < 0.0f || a[2] < 0.0f || (a[0] <= 0.0f && a[1] <= 0.0f && a[2] <= 0.0f))
        rowError("attenuation", i, "must be 3 numbers >= 0, not all zero");
    }
    if (rng.given && !(*rng.row(i) > 0.0f)) rowError("ranges", i, "must be > 0 (inf: no range)");
    if (inner.given && !(*inner.row(i) >= 0.0f && *inner.row(i) <= kHalfPi))
      rowError("inner_cones", i, "must be in [0, pi/2] radians");
    if (outer.given && !(*outer.row(i) >= 0.0f && *outer.row(i) <= kHalfPi))
      rowError("outer_cones", i, "must be in [0, pi/2] radians");
    if (expo.given && *expo.row(i) < 0.0f) rowError("spot_exponents", i, "must be >= 0");
  }

  holder->checkEditable();
  std::vector<Light>& lights = holder->scene.lights;
  const size_t first = lights.size();
  lights.reserve(first + n);
  auto vec3 = [](const float* p) { return Vec3(p[0], p[1], p[2]); };
  for (size_t i = 0; i < n; ++i) {
    Light l;
    l.type = kind;
    // As the glTF loader makes a KHR_lights_punctual light: diffuse and
    // specular colour x intensity, no ambient, inverse-square attenuation.
    const Vec3 colour = col.given ? vec3(col.row(i)) : Vec3(1.0f);
    const float intensity = inten.given ? *inten.row(i) : 1.0f;
    l.ambient = amb.given ? vec3(amb.row(i)) : Vec3(0.0f);
    l.diffuse = dif.given ? vec3(dif.row(i)) : colour * intensity;
    l.specular = spe.given ? vec3(spe.row(i)) : colour * intensity;
    if (placed) {
      l.position = vec3(pos.row(i));
      l.attenuation = Vec3(0.0f, 0.0f, 1.0f);
      l.range = rng.given ? *rng.row(i) : tessera::kInfinity;
    }
    if (att.given) l.attenuation = vec3(att.row(i));
    if (aimed) {
      // Normalized in double, as the loader normalizes a node's axis.
      const tessera::DVec3 d(vec3(dir.row(i)));
      l.direction = Vec3(d / glm::length(d));
    }
    if (kind == LightType::Spot) {
      l.inner_cone = inner.given ? *inner.row(i) : 0.0f;
      l.outer_cone = outer.given ? *outer.row(i) : tessera::kPi / 4.0f;
    }
    if (expo.given) l.spot_exponent = *expo.row(i);
    lights.push_back(std::move(l));
  }
  return py::module_::import("builtins").attr("range")(first, first + n);
}

std::string loadErrorHint(const tessera::Error& e) {
  // The CLI's hints (app/main.cpp) with the keyword in place of the flag.
  if (e.kind == tessera::ErrorKind::Resource && e.message.find("memory budget") != std::string::npos)
    return " (set it with memory_budget_mb=)";
  if (e.message.find("outside the scene's folder") != std::string::npos)
    return " (allow it with allow_paths=[DIR])";
  return {};
}

}  // namespace

uint64_t budgetBytes(const py::object& mb, const char* what) {
  if (mb.is_none()) return 0;
  long long v = 0;
  try {
    v = mb.cast<long long>();
  } catch (const py::cast_error&) {
    usage(std::string(what) + " expects a whole number of MB");
  }
  if (v < 1 || v >= (1LL << 44)) usage(std::string(what) + " expects a size in MB >= 1");
  return uint64_t(v) << 20;
}

std::optional<Camera> cameraValue(const py::handle& value) {
  if (!py::isinstance<PyCamera>(value)) return std::nullopt;
  return value.cast<PyCamera>().value();
}

py::object cameraObject(const Camera& camera) { return py::cast(PyCamera::standalone(camera)); }

void bindScene(py::module_& m) {
  bindLight(m);
  bindCamera(m);
  bindMaterial(m);
  bindList<Light>(m, "LightList",
                  "scene.lights: the scene's lights, a sequence; items edit the scene's own\n"
                  "lights. append() and item assignment copy; del and clear() remove.",
                  true);
  bindList<Camera>(m, "CameraList",
                   "scene.cameras: every camera node of the file, in node order. Editing one\n"
                   "does not change scene.camera (the camera a render uses); assign it:\n"
                   "scene.camera = scene.cameras[1].",
                   true);
  bindList<Material>(m, "MaterialList",
                     "scene.materials: the scene's materials; items edit them. Meshes refer to\n"
                     "materials by index, so materials can be replaced or appended, not removed.",
                     false);

  py::class_<SceneHolder, SceneRef> scene(
      m, "Scene",
      "A scene: meshes placed by instances, materials, lights, cameras and the\n"
      "global ambient light. tessera.load(path) reads one from glTF; Scene() is an\n"
      "empty one (add lights; meshes come from glTF files for now).\n"
      "\n"
      "Cameras, lights and materials are read and edited in place:\n"
      "    scene.lights[0].diffuse = (1, 0.5, 0)\n"
      "    scene.add_lights(\"point\", positions, colours, ranges=r)  # NumPy arrays\n"
      "A scene may be rendered from several threads at once; it cannot be edited\n"
      "while a render reads it (UsageError).");
  scene.def(py::init([] { return std::make_shared<SceneHolder>(); }), "An empty scene.");
  scene.def_property_readonly(
      "path", [](const SceneHolder& h) { return h.path; },
      "The file it was loaded from, as given to tessera.load ('' for Scene()).");
  scene.def_property(
      "name", [](const SceneHolder& h) { return h.scene.name; },
      [](SceneHolder& h, const std::string& v) {
        h.checkEditable();
        h.scene.name = v;
      },
      "The glTF scene's name.");
  scene.def_property_readonly(
      "warnings", [](const SceneHolder& h) { return h.warnings; },
      "The loader's warnings, one line each naming the file.");
  scene.def_property_readonly(
      "load_ms", [](const SceneHolder& h) { return h.load_ms; },
      "Milliseconds tessera.load took (0 for Scene()).");
  scene.def_property(
      "ambient", [](const SceneHolder& h) { return fromVec3(h.scene.ambient); },
      [](SceneHolder& h, const py::object& v) {
        const Vec3 a = toVec3(v, "ambient");
        h.checkEditable();
        h.scene.ambient = a;
      },
      "La_scene, the global ambient light (linear RGB).");
  scene.def_property(
      "camera",
      [](const SceneRef& h) -> py::object {
        if (!h->scene.camera) return py::none();
        return py::cast(PyCamera{h, kActiveCamera, nullptr});
      },
      [](const SceneRef& h, const py::object& v) {
        std::optional<Camera> cam;
        if (!v.is_none()) {
          if (!py::isinstance<PyCamera>(v)) usage("scene.camera expects a tessera.Camera or None");
          cam = v.cast<PyCamera>().value();
        }
        h->checkEditable();
        h->scene.camera = std::move(cam);
      },
      "The camera a render uses (edits change it), or None: the renderer then frames\n"
      "the scene (docs/scene-conventions.md). Assigning copies the camera.");
  scene.def_property_readonly(
      "cameras", [](const SceneRef& h) { return ElementList<Camera>{h}; },
      "The file's cameras (CameraList).");
  scene.def_property_readonly(
      "lights", [](const SceneRef& h) { return ElementList<Light>{h}; },
      "The scene's lights (LightList), ambient lights included.");
  scene.def_property_readonly(
      "materials", [](const SceneRef& h) { return ElementList<Material>{h}; },
      "The scene's materials (MaterialList).");
  scene.def_property_readonly(
      "triangle_count", [](const SceneHolder& h) { return h.scene.triangleCount(); },
      "Triangles over every instance.");
  scene.def_property_readonly(
      "mesh_count", [](const SceneHolder& h) { return h.scene.meshes.size(); }, "Meshes.");
  scene.def_property_readonly(
      "instance_count", [](const SceneHolder& h) { return h.scene.instances.size(); },
      "Mesh instances (placed meshes).");
  scene.def_property_readonly(
      "animations",
      [](const SceneHolder& h) {
        std::vector<std::string> names;
        for (const tessera::Animation& a : h.scene.animations) names.push_back(a.name);
        return names;
      },
      "The names of the file's animations, in order (render(animation=) takes a\n"
      "name or an index into this list).");
  scene.def(
      "animation_time_range",
      [](const SceneHolder& h, const py::object& animation) -> py::object {
        tessera::AnimationSelection which;
        if (py::isinstance<py::int_>(animation)) {
          const long long i = animation.cast<long long>();
          if (i < 0 || i > 0xFFFFFFFFLL) usage("animation index must be >= 0");
          which = tessera::AnimationSelection::byIndex(uint32_t(i));
        } else if (!animation.is_none()) {
          tessera::Expected<tessera::AnimationSelection> a =
              tessera::parseAnimationSelection(py::str(animation).cast<std::string>());
          if (!a) raise(a.error());
          which = *a;
        }
        tessera::Expected<std::optional<tessera::TimeRange>> r =
            tessera::animationTimeRange(h.scene, which);
        if (!r) raise(r.error());
        if (!*r) return py::none();
        return py::make_tuple((*r)->start, (*r)->end);
      },
      py::arg("animation") = py::none(),
      "(start, end) in seconds that the selected animations' keys cover (None: all\n"
      "of them), or None when there are no keys.");
  scene.def(
      "select_camera",
      [](const SceneRef& h, const py::object& index_or_name) {
        const std::string key = py::str(index_or_name);
        tessera::Expected<Camera> cam = tessera::selectCamera(h->scene, key);
        if (!cam)
          raise(tessera::makeError(cam.error().kind, (h->path.empty() ? std::string() : h->path + ": ") +
                                                         cam.error().message));
        h->checkEditable();
        h->scene.camera = *cam;
        return PyCamera{h, kActiveCamera, nullptr};
      },
      py::arg("index_or_name"),
      "Makes the file's camera of that glTF camera index (int or '1') or name the\n"
      "scene's camera, as the CLI's --camera does, and returns it. UsageError,\n"
      "listing the cameras, when none matches.");
  scene.def(
      "add_lights", &addLights, py::arg("kind"), py::arg("positions") = py::none(),
      py::arg("colours") = py::none(), py::kw_only(), py::arg("directions") = py::none(),
      py::arg("intensities") = py::none(), py::arg("ambient") = py::none(),
      py::arg("diffuse") = py::none(), py::arg("specular") = py::none(),
      py::arg("attenuation") = py::none(), py::arg("ranges") = py::none(),
      py::arg("inner_cones") = py::none(), py::arg("outer_cones") = py::none(),
      py::arg("spot_exponents") = py::none(),
      "Appends N lights of one kind from NumPy arrays; returns the range of their\n"
      "indices in scene.lights.\n"
      "\n"
      "kind: 'point', 'spot' or 'distant' ('directional' too).\n"
      "positions: N x 3 (point, spot). directions: N x 3 (spot, distant), the way\n"
      "    the light travels, normalized here.\n"
      "Per light, an N x 3 (or N) array, or one (3,) row (or scalar) for all:\n"
      "    colours (3, default 1) and intensities (default 1): diffuse = specular =\n"
      "        colour x intensity, as glTF's KHR_lights_punctual;\n"
      "    ambient (default 0), diffuse, specular: set the colours directly;\n"
      "    attenuation (a, b, c) of 1 / (a + b d + c d^2): default (0, 0, 1), the\n"
      "        inverse square law (point, spot);\n"
      "    ranges (default inf: none; point, spot);\n"
      "    inner_cones (default 0), outer_cones (default pi/4): radians in\n"
      "        [0, pi/2] (spot); spot_exponents (default 0).\n"
      "The defaults are a glTF light's, so arrays give the image the same lights\n"
      "in a glTF file give. Arrays may be float32, float64 or integer; float64 is\n"
      "rounded to float32. A wrong shape or dtype, a NaN or an infinity (other\n"
      "than in ranges), or a value out of range raises UsageError naming the\n"
      "argument and the light, and adds nothing.");
  scene.def(
      "copy",
      [](SceneHolder& h) {
        auto c = std::make_shared<SceneHolder>();
        std::shared_lock<std::shared_mutex> lock(h.camera_mutex);  // see Element::readLock
        c->scene = h.scene;  // textures are shared pointers: no texel copied
        c->warnings = h.warnings;
        c->path = h.path;
        c->load_ms = h.load_ms;
        return c;
      },
      "A deep copy (meshes and lights copied; textures shared, they are immutable).");
  scene.def("__repr__", [](const SceneHolder& h) {
    return "<tessera.Scene" + (h.path.empty() ? std::string() : " '" + h.path + "'") + ": " +
           std::to_string(h.scene.meshes.size()) + " meshes, " +
           std::to_string(h.scene.triangleCount()) + " triangles, " +
           std::to_string(h.scene.lights.size()) + " lights, " +
           std::to_string(h.scene.cameras.size()) + " cameras>";
  });

  m.def(
      "load",
      [](const std::filesystem::path& path, const std::vector<std::filesystem::path>& allow_paths,
         const py::object& memory_budget_mb, int scene_index) {
        tessera::LoadOptions options;
        options.scene_index = scene_index;
        for (const auto& dir : allow_paths) {
          std::error_code ec;
          if (dir.empty() || !std::filesystem::is_directory(dir, ec))
            usage("allow_paths: " + dir.string() + ": not a folder");
          options.allowed_paths.push_back(dir);
        }
        options.memory_budget = budgetBytes(memory_budget_mb, "memory_budget_mb");
        if (scene_index < -1) usage("scene_index expects a scene index >= 0");
        auto holder = std::make_shared<SceneHolder>();
        std::optional<tessera::Error> error;
        {
          py::gil_scoped_release release;
          const auto t0 = std::chrono::steady_clock::now();
          tessera::Expected<tessera::LoadedScene> loaded = tessera::loadGltf(path, options);
          if (loaded) {
            holder->scene = std::move(loaded->scene);
            holder->warnings = std::move(loaded->warnings);
          } else {
            error = loaded.error();
          }
          holder->load_ms =
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        }
        if (error) raise(tessera::makeError(error->kind, error->message + loadErrorHint(*error)));
        holder->path = path.string();
        return holder;
      },
      py::arg("path"), py::arg("allow_paths") = std::vector<std::filesystem::path>{},
      py::arg("memory_budget_mb") = py::none(), py::kw_only(), py::arg("scene_index") = -1,
      "Loads a glTF 2.0 file (.gltf or .glb) into a Scene.\n"
      "\n"
      "allow_paths: folders besides the scene's own that buffer and image URIs may\n"
      "    name (the CLI's --allow-path).\n"
      "memory_budget_mb: bytes the load may hold, in MB (default: half of the\n"
      "    physical memory; the CLI's --memory-budget).\n"
      "scene_index: the glTF scene to load (default: the file's default scene).\n"
      "Raises SceneError (unreadable or invalid file), ResourceError (over the\n"
      "budget) or UsageError, with the CLI's one-line message. The GIL is released\n"
      "while the file loads. Loader warnings are in scene.warnings.");
}

}  // namespace tpy
