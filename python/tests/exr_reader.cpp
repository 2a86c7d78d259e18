// _tessera_test_exr: the tests' EXR reader. Reads every channel of an EXR
// file with OpenEXR itself (not through Tessera) into H x W float32 NumPy
// arrays, so the tests can compare the files the CLI writes with the arrays
// the module hands out, bit for bit. Debian 12 has no python3-openexr.
#include <string>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImathBox.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace py = pybind11;

PYBIND11_MODULE(_tessera_test_exr, m) {
  m.doc() = "Test helper: read an EXR's channels with OpenEXR (never installed).";
  m.def(
      "read",
      [](const std::string& path) {
        Imf::InputFile file(path.c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        py::dict out;
        Imf::FrameBuffer fb;
        for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
          if (it.channel().type != Imf::FLOAT) throw std::runtime_error(path + ": channel not FLOAT");
          py::array_t<float> a({h, w});
          char* base = reinterpret_cast<char*>(a.mutable_data()) -
                       (size_t(dw.min.x) + size_t(dw.min.y) * size_t(w)) * sizeof(float);
          fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(w)));
          out[py::str(it.name())] = a;
        }
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return out;
      },
      py::arg("path"), "Every channel of the EXR at `path`: {name: H x W float32}.");
  m.def(
      "compression",
      [](const std::string& path) {
        Imf::InputFile file(path.c_str());
        return int(file.header().compression());
      },
      py::arg("path"), "The file's compression (Imf::Compression as int; ZIP is 3).");
}
