// The tessera Python module: the module itself, its exceptions and the
// conversions the other files share. Scenes are bound in scene_bindings.cpp,
// the renderer, frames and output in render_bindings.cpp.
#include <cmath>
#include <string>

#include "common.h"

namespace tpy {
namespace {

// The exception classes, made once when the module is imported.
py::handle g_error, g_usage, g_scene, g_output, g_resource, g_cancelled;

py::handle makeException(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("tessera.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return py::handle(type);  // the module keeps the reference
}

}  // namespace

tessera::Vec3 toVec3(const py::handle& value, const char* what) {
  py::array_t<double, py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    usage(std::string(what) + " expects 3 numbers");
  const tessera::Vec3 v(float(a.at(0)), float(a.at(1)), float(a.at(2)));
  if (!tessera::isFinite(v)) usage(std::string(what) + " must be finite");
  return v;
}

tessera::Vec4 toVec4(const py::handle& value, const char* what) {
  py::array_t<double, py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 4)
    usage(std::string(what) + " expects 4 numbers");
  const tessera::Vec4 v(float(a.at(0)), float(a.at(1)), float(a.at(2)), float(a.at(3)));
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(v[i])) usage(std::string(what) + " must be finite");
  }
  return v;
}

py::tuple fromVec3(const tessera::Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }
py::tuple fromVec4(const tessera::Vec4& v) { return py::make_tuple(v.x, v.y, v.z, v.w); }

tessera::Mat4 toMat4(const py::handle& value, const char* what) {
  py::array_t<double, py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    usage(std::string(what) + " expects a 4x4 matrix");
  tessera::Mat4 m(1.0f);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const float x = float(a.at(r, c));
      if (!std::isfinite(x)) usage(std::string(what) + " must be finite");
      m[c][r] = x;
    }
  }
  return m;
}

py::array_t<float> fromMat4(const tessera::Mat4& m) {
  py::array_t<float> a({4, 4});
  auto w = a.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) w(r, c) = m[c][r];
  }
  return a;
}

float finiteFloat(const py::handle& value, const char* what) {
  double x = 0.0;
  try {
    x = value.cast<double>();
  } catch (const py::cast_error&) {
    usage(std::string(what) + " expects a number");
  }
  if (!std::isfinite(x)) usage(std::string(what) + " must be finite");
  return float(x);
}

void bindErrors(py::module_& m) {
  g_error = makeException(
      m, "Error",
      "Base class of every error Tessera raises. str(e) is the one-line message the\n"
      "command-line tool prints (without its 'tessera: ' prefix), naming the file\n"
      "and the problem; keyword arguments stand where the CLI would name a flag.",
      py::make_tuple(py::handle(PyExc_Exception)));
  g_usage = makeException(
      m, "UsageError",
      "A bad argument or setting from the caller: an unknown name, an array of the\n"
      "wrong shape or dtype, a NaN, a value out of range. Also a ValueError.",
      py::make_tuple(g_error, py::handle(PyExc_ValueError)));
  g_scene = makeException(m, "SceneError",
                          "The scene file is unreadable or invalid, or a scene edited in\n"
                          "Python has a broken reference (the CLI's exit code 3).",
                          py::make_tuple(g_error));
  g_output = makeException(m, "OutputError",
                           "An output file could not be written (the CLI's exit code 4).\n"
                           "Nothing partial is left behind.",
                           py::make_tuple(g_error));
  g_resource = makeException(
      m, "ResourceError",
      "A size or memory limit would be exceeded (the CLI's exit code 5); raise the\n"
      "limit with memory_budget_mb= where the message says so.",
      py::make_tuple(g_error));
  g_cancelled = makeException(m, "CancelledError",
                              "The render was stopped by Renderer.cancel().",
                              py::make_tuple(g_error));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const TesseraException& e) {
      py::handle type;
      switch (e.error.kind) {
        case tessera::ErrorKind::Usage: type = g_usage; break;
        case tessera::ErrorKind::Scene: type = g_scene; break;
        case tessera::ErrorKind::Output: type = g_output; break;
        case tessera::ErrorKind::Resource: type = g_resource; break;
        case tessera::ErrorKind::Cancelled: type = g_cancelled; break;
      }
      if (!type) type = g_error;
      PyErr_SetString(type.ptr(), e.error.message.c_str());
    }
  });
}

}  // namespace tpy

PYBIND11_MODULE(tessera, m) {
  m.doc() =
      "Tessera: a tile-based, multithreaded, deferred CPU rasterizer with Phong lighting.\n"
      "\n"
      "    import tessera\n"
      "    scene = tessera.load(\"assets/default/room.gltf\")\n"
      "    renderer = tessera.Renderer()            # reuses its buffers frame to frame\n"
      "    frame = renderer.render(scene, width=1920, height=1080, aovs=(\"depth\",))\n"
      "    frame.aov(\"depth\")                     # H x W float32, a view, no copy\n"
      "    frame.gbuffer[\"kd.r\"]                  # every G-buffer plane, a view each\n"
      "    frame.beauty                             # H x W x 4 float32 (interleaved once)\n"
      "    tessera.write_exr(\"out.exr\", frame)     # the file `tessera render` writes\n"
      "\n"
      "Scenes come from glTF 2.0 (tessera.load) and are edited in place: their\n"
      "cameras, lights and materials, and Scene.add_lights for lights from NumPy\n"
      "arrays (a million lights without a glTF file).\n"
      "\n"
      "Images are planar in Tessera (one array per channel). Every single-channel\n"
      "array the module hands out (Frame.channel, Frame.gbuffer, Frame.aov('depth'),\n"
      "Frame.aov('lightcount')) is a read-only view of the frame's memory: its .base\n"
      "is the Frame, which stays alive as long as the array does. The H x W x C\n"
      "arrays (Frame.beauty, Frame.variant, Frame.aov('normal'), ...) interleave the\n"
      "planes once, on first access, into an array cached on the Frame.\n"
      "\n"
      "Errors raise tessera.Error subclasses: UsageError, SceneError, OutputError,\n"
      "ResourceError, CancelledError.";
  m.attr("__version__") = "0.1.0";
  tpy::bindErrors(m);
  tpy::bindScene(m);
  tpy::bindRender(m);
}
