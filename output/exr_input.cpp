// OpenEXR input: every part of a file, every channel as stored.

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfPartType.h>
#include <ImfThreading.h>
#include <ImfVersion.h>

#include <exception>
#include <filesystem>
#include <string>
#include <system_error>

#include "output/exr_header.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

// The windows, channels (with room for their pixels), compression and
// attributes of one part, and the frame buffer that reads its pixels into
// `image`. An empty string on success, else the problem.
std::string prepare(const Imf::Header& h, ExrImage& image, Imf::FrameBuffer& frame) {
  const Imath::Box2i& dw = h.dataWindow();
  const Imath::Box2i& disp = h.displayWindow();
  image.data_window = PixelRect{dw.min.x, dw.min.y, dw.max.x + 1, dw.max.y + 1};
  image.display_window = PixelRect{disp.min.x, disp.min.y, disp.max.x + 1, disp.max.y + 1};
  const std::optional<ExrCompression> compression = exrCompression(h.compression());
  // Other compressions read fine; written again they become the default.
  image.compression = compression.value_or(kDefaultExrCompression);
  image.attributes = readExrAttributes(h);
  const int64_t w = int64_t(dw.max.x) - dw.min.x + 1;
  const int64_t rows = int64_t(dw.max.y) - dw.min.y + 1;
  if (w <= 0 || rows <= 0 || w * rows > (int64_t{1} << 31))
    return "a data window of " + std::to_string(w) + "x" + std::to_string(rows) +
           " pixels (too large or empty)";
  for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
    const Imf::Channel& ch = c.channel();
    if (ch.xSampling != 1 || ch.ySampling != 1)
      return std::string("channel \"") + c.name() + "\" is subsampled";
    ExrChannelPixels pixels;
    pixels.name = c.name();
    size_t size = 4;
    switch (ch.type) {
      case Imf::UINT: pixels.type = ExrPixelType::Uint; break;
      case Imf::HALF: pixels.type = ExrPixelType::Half; size = 2; break;
      case Imf::FLOAT: pixels.type = ExrPixelType::Float; break;
      default: return std::string("channel \"") + c.name() + "\" has an unknown type";
    }
    pixels.bytes.resize(size * size_t(w) * size_t(rows));
    image.channels.push_back(std::move(pixels));
  }
  for (ExrChannelPixels& p : image.channels) {
    const size_t size = p.type == ExrPixelType::Half ? 2 : 4;
    const Imf::PixelType type = p.type == ExrPixelType::Half    ? Imf::HALF
                                : p.type == ExrPixelType::Uint  ? Imf::UINT
                                                                : Imf::FLOAT;
    frame.insert(p.name,
                 Imf::Slice::Make(type, p.bytes.data(), dw.min, w, rows, size, size * size_t(w)));
  }
  return {};
}

Expected<bool> checkPath(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return makeError(ErrorKind::Scene, path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec))
    return makeError(ErrorKind::Scene, path.string() + ": not a regular file");
  return true;
}

}  // namespace

Expected<ExrImage> readExr(const std::filesystem::path& path) {
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Scene, path.string() + ": " + problem);
  };
  if (Expected<bool> ok = checkPath(path); !ok) return ok.error();
  try {
    Imf::InputFile in(path.c_str(), Imf::globalThreadCount());
    if (Imf::isMultiPart(in.version())) return fail("a multi-part EXR (one part expected)");
    if (Imf::isNonImage(in.version())) return fail("a deep EXR (flat images expected)");
    ExrImage image;
    Imf::FrameBuffer frame;
    if (std::string problem = prepare(in.header(), image, frame); !problem.empty())
      return fail(problem);
    in.setFrameBuffer(frame);
    if (!in.isComplete()) return fail("incomplete (truncated or still being written)");
    const Imath::Box2i& dw = in.header().dataWindow();
    in.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const std::exception& e) {
    return fail(std::string("not a readable EXR: ") + e.what());
  } catch (...) {
    return fail("not a readable EXR");
  }
}

Expected<std::vector<ExrPart>> readExrParts(const std::filesystem::path& path) {
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Scene, path.string() + ": " + problem);
  };
  if (Expected<bool> ok = checkPath(path); !ok) return ok.error();
  try {
    Imf::MultiPartInputFile in(path.c_str(), Imf::globalThreadCount());
    if (!in.partComplete(0) && in.parts() == 1)
      return fail("incomplete (truncated or still being written)");
    std::vector<ExrPart> parts;
    for (int i = 0; i < in.parts(); ++i) {
      const Imf::Header& h = in.header(i);
      if (h.hasType() && h.type() != Imf::SCANLINEIMAGE && h.type() != Imf::TILEDIMAGE)
        return fail("a deep EXR (flat images expected)");
      if (!in.partComplete(i)) return fail("incomplete (truncated or still being written)");
      ExrPart part;
      part.name = h.hasName() ? h.name() : std::string();
      Imf::FrameBuffer frame;
      if (std::string problem = prepare(h, part.image, frame); !problem.empty())
        return fail(problem);
      Imf::InputPart reader(in, i);
      reader.setFrameBuffer(frame);
      const Imath::Box2i& dw = h.dataWindow();
      reader.readPixels(dw.min.y, dw.max.y);
      parts.push_back(std::move(part));
    }
    return parts;
  } catch (const std::exception& e) {
    return fail(std::string("not a readable EXR: ") + e.what());
  } catch (...) {
    return fail("not a readable EXR");
  }
}

}  // namespace tessera
