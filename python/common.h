// What the binding's translation units share: the exception mapping, the
// scene holder (a Scene shared by Python objects that refer into it) and the
// small conversions between Python values and Tessera's vocabulary.
//
// The binding sees Tessera's public API only (<tessera/...>), as a user does.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <tessera/error.h>
#include <tessera/math.h>
#include <tessera/scene.h>

namespace py = pybind11;

namespace tpy {

// A Tessera error on its way to Python: translated to tessera.UsageError,
// SceneError, OutputError, ResourceError or CancelledError.
struct TesseraException {
  tessera::Error error;
};

[[noreturn]] inline void raise(const tessera::Error& e) { throw TesseraException{e}; }
[[noreturn]] inline void usage(const std::string& message) {
  raise(tessera::makeError(tessera::ErrorKind::Usage, message));
}

// A scene and what came with it. Python's Scene, and every Light, Camera and
// Material that refers into it, holds one of these by shared pointer, so an
// element outlives nothing it points at.
struct SceneHolder {
  tessera::Scene scene;
  std::vector<std::string> warnings;  // the loader's
  std::string path;                   // as given to tessera.load; empty for a scene built in code
  double load_ms = 0.0;
  // Renders reading the scene right now. Changed and read with the GIL held,
  // so an edit (which holds the GIL throughout) cannot overlap a render.
  int renders_in_flight = 0;
  // Renders share it; a render with a camera of its own (which swaps
  // scene.camera for its duration) takes it alone.
  std::shared_mutex camera_mutex;

  // UsageError while a render (in another Python thread) reads the scene.
  void checkEditable() const {
    if (renders_in_flight > 0)
      usage("the scene is being rendered (in another thread); edit it when the render returns");
  }
};
using SceneRef = std::shared_ptr<SceneHolder>;

// Vectors from and to Python: any sequence or array of N numbers in, a tuple out.
tessera::Vec3 toVec3(const py::handle& value, const char* what);
tessera::Vec4 toVec4(const py::handle& value, const char* what);
py::tuple fromVec3(const tessera::Vec3& v);
py::tuple fromVec4(const tessera::Vec4& v);
// A 4x4 matrix as NumPy writes it (rows are rows: m[row, col]); GLM stores columns.
tessera::Mat4 toMat4(const py::handle& value, const char* what);
py::array_t<float> fromMat4(const tessera::Mat4& m);

// memory_budget_mb as bytes (None: 0, the library's default), as the CLI reads MB.
uint64_t budgetBytes(const py::object& mb, const char* what);

// A finite float, else UsageError naming `what`.
float finiteFloat(const py::handle& value, const char* what);

// A tessera.Camera's value (nullopt when `value` is not one), and a
// free-standing tessera.Camera holding `camera`.
std::optional<tessera::Camera> cameraValue(const py::handle& value);
py::object cameraObject(const tessera::Camera& camera);

void bindErrors(py::module_& m);
void bindScene(py::module_& m);
void bindRender(py::module_& m);

}  // namespace tpy
