// OpenEXR output: every channel FLOAT, ZIP compressed, scanlines top to bottom.

#include <IexBaseExc.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <mutex>
#include <thread>
#include <exception>
#include <set>
#include <string>

#include "output/atomic_file.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

// An Imf::OStream over the AtomicFile's FILE*, so that every byte, including
// the line offsets ~OutputFile writes (and whose errors it swallows), goes
// through one stream whose first error is kept with its errno text.
class FileStream final : public Imf::OStream {
 public:
  FileStream(std::FILE* file, const std::string& name) : Imf::OStream(name.c_str()), file_(file) {}

  void write(const char c[], int n) override {
    const auto count = static_cast<std::size_t>(n);
    if (std::fwrite(c, 1, count, file_) != count) fail("cannot write");
    position_ += count;
  }

  // Tracked here rather than with ftello: ~OutputFile calls tellp outside
  // its try block, so it must not throw.
  uint64_t tellp() override { return position_; }

  void seekp(uint64_t pos) override {
    if (::fseeko(file_, static_cast<off_t>(pos), SEEK_SET) != 0) fail("cannot seek");
    position_ = pos;
  }

  const std::string& ioError() const { return ioError_; }

 private:
  [[noreturn]] void fail(const char* what) {
    const int err = errno;
    if (ioError_.empty()) ioError_ = std::string(what) + ": " + std::strerror(err);
    throw Iex::IoExc(ioError_);
  }

  std::FILE* file_;
  uint64_t position_ = 0;
  std::string ioError_;
};

Status validate(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels) {
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Usage, path.string() + ": " + problem);
  };
  if (width <= 0 || height <= 0) {
    return fail("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is not positive");
  }
  if (channels.empty()) return fail("no channels to write");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const ImageChannel& channel = channels[i];
    if (channel.name.empty()) return fail("channel " + std::to_string(i) + " has no name");
    if (channel.data == nullptr) return fail("channel \"" + channel.name + "\" has no data");
    if (!seen.insert(channel.name).second) {
      return fail("channel \"" + channel.name + "\" is listed twice");
    }
  }
  return {};
}

Imath::Box2i box(const PixelRect& r) { return Imath::Box2i({r.x0, r.y0}, {r.x1 - 1, r.y1 - 1}); }

// One channel to write: the address of the pixel at `origin` and strides.
struct Source {
  std::string name;
  Imf::PixelType type;
  const void* origin_pixel;
  Imath::V2i origin;
  size_t x_stride, y_stride;
};

// OpenEXR compresses on its process-wide thread pool, which is empty until
// someone sizes it. The library sizes it once, to the machine's cores, unless
// the caller already chose a count (which it keeps).
void ensureExrThreadPool() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (Imf::globalThreadCount() == 0)
      Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
  });
}

// Every EXR this library writes: ZIP, increasing y, the header's defaults.
Status writeImf(const std::filesystem::path& path, const PixelRect& display,
                const PixelRect& data, const std::vector<Source>& sources) {
  Expected<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();

  FileStream stream(file->stream(), path.string());
  try {
    // y grows downward in EXR too. With display == data this is
    // Imf::Header(width, height).
    Imf::Header header(box(display), box(data));
    header.compression() = Imf::ZIP_COMPRESSION;
    header.lineOrder() = Imf::INCREASING_Y;
    Imf::FrameBuffer frame;
    for (const Source& s : sources) {
      header.channels().insert(s.name, Imf::Channel(s.type));
      frame.insert(s.name, Imf::Slice::Make(s.type, s.origin_pixel, s.origin,
                                            int64_t(s.y_stride / s.x_stride),
                                            int64_t(data.y1) - s.origin.y, s.x_stride,
                                            s.y_stride));
    }
    ensureExrThreadPool();
    Imf::OutputFile out(stream, header, Imf::globalThreadCount());
    out.setFrameBuffer(frame);
    out.writePixels(data.height());
  } catch (const std::exception& e) {
    return file->error(stream.ioError().empty() ? e.what() : stream.ioError());
  } catch (...) {
    return file->error("unknown error from OpenEXR");
  }
  if (!stream.ioError().empty()) return file->error(stream.ioError());
  return file->commit();
}

Imf::PixelType imfType(ExrPixelType t) {
  switch (t) {
    case ExrPixelType::Uint: return Imf::UINT;
    case ExrPixelType::Half: return Imf::HALF;
    case ExrPixelType::Float: break;
  }
  return Imf::FLOAT;
}

}  // namespace

Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels) {
  return writeExr(path, width, height, channels, PixelRect{0, 0, width, height});
}

Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels, const PixelRect& data_window) {
  if (Status valid = validate(path, width, height, channels); !valid) return valid;
  const PixelRect& r = data_window;
  if (r.empty() || r.x0 < 0 || r.y0 < 0 || r.x1 > width || r.y1 > height) {
    return makeError(ErrorKind::Usage,
                     path.string() + ": data window " + std::to_string(r.x0) + "," +
                         std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
                         std::to_string(r.y1) + " is empty or outside the " +
                         std::to_string(width) + "x" + std::to_string(height) + " frame");
  }
  std::vector<Source> sources;
  const size_t row_bytes = sizeof(float) * static_cast<size_t>(width);
  for (const ImageChannel& channel : channels) {
    sources.push_back({channel.name, Imf::FLOAT, channel.data, Imath::V2i(0, 0), sizeof(float),
                       row_bytes});
  }
  return writeImf(path, PixelRect{0, 0, width, height}, r, sources);
}

Status writeExrImage(const std::filesystem::path& path, const ExrImage& image) {
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Usage, path.string() + ": " + problem);
  };
  const PixelRect& d = image.data_window;
  const PixelRect& w = image.display_window;
  if (d.empty() || w.empty()) return fail("an empty data or display window");
  if (image.channels.empty()) return fail("no channels to write");
  std::set<std::string> seen;
  std::vector<Source> sources;
  const size_t pixels = size_t(d.width()) * size_t(d.height());
  for (const ExrChannelPixels& c : image.channels) {
    if (c.name.empty() || !seen.insert(c.name).second)
      return fail("a channel without a name or listed twice");
    const size_t size = c.type == ExrPixelType::Half ? 2 : 4;
    if (c.bytes.size() != pixels * size)
      return fail("channel \"" + c.name + "\" does not hold the data window's pixels");
    sources.push_back({c.name, imfType(c.type), c.bytes.data(), Imath::V2i(d.x0, d.y0), size,
                       size * size_t(d.width())});
  }
  return writeImf(path, w, d, sources);
}

}  // namespace tessera
