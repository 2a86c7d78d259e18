// Reads float channels of an OpenEXR file written by the CLI, for whole-frame
// comparisons of its output with the reference renderer.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>

namespace reference {

struct ExrPlanes {
  int width = 0, height = 0;
  std::map<std::string, std::vector<float>> planes;  // row 0 at the top
};

inline ExrPlanes readExr(const std::filesystem::path& path, const std::vector<std::string>& names) {
  Imf::InputFile in(path.c_str());
  const Imath::Box2i dw = in.header().dataWindow();
  ExrPlanes out;
  out.width = dw.max.x - dw.min.x + 1;
  out.height = dw.max.y - dw.min.y + 1;
  Imf::FrameBuffer fb;
  for (const std::string& n : names) {
    std::vector<float>& p = out.planes[n];
    p.assign(size_t(out.width) * size_t(out.height), 0.0f);
    char* base = reinterpret_cast<char*>(p.data()) -
                 (ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * out.width) * ptrdiff_t(sizeof(float));
    fb.insert(n.c_str(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(out.width)));
  }
  in.setFrameBuffer(fb);
  in.readPixels(dw.min.y, dw.max.y);
  return out;
}

}  // namespace reference
