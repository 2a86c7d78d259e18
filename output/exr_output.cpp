// OpenEXR output: scanline files (one part or several), top to bottom, the
// channels float or half, compressed on the frame's threads.

#include <IexBaseExc.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfThreading.h>
#include <Imath/half.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "output/atomic_file.h"
#include "output/exr_header.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

// An Imf::OStream over the AtomicFile's FILE*, so that every byte, including
// the line offsets ~OutputFile writes (and whose errors it swallows), goes
// through one stream whose first error is kept with its errno text.
//
// Every kWritebackBytes the bytes written so far start going to disk, so
// that the fsync at the end waits for the last piece only (writing 33 MB
// and then syncing it took 30-40 ms here, the disk idle meanwhile).
class FileStream final : public Imf::OStream {
 public:
  FileStream(AtomicFile& file, const std::string& name)
      : Imf::OStream(name.c_str()), atomic_(file), file_(file.stream()) {}

  void write(const char c[], int n) override {
    const auto count = static_cast<std::size_t>(n);
    if (std::fwrite(c, 1, count, file_) != count) fail("cannot write");
    position_ += count;
    if (position_ >= written_back_ + kWritebackBytes) {
      atomic_.startWriteback(written_back_, position_);
      written_back_ = position_;
    }
  }

  // Tracked here rather than with ftello: ~OutputFile calls tellp outside
  // its try block, so it must not throw.
  uint64_t tellp() override { return position_; }

  void seekp(uint64_t pos) override {
    if (::fseeko(file_, static_cast<off_t>(pos), SEEK_SET) != 0) fail("cannot seek");
    position_ = pos;
    written_back_ = std::min(written_back_, pos);
  }

  const std::string& ioError() const { return ioError_; }

 private:
  [[noreturn]] void fail(const char* what) {
    const int err = errno;
    if (ioError_.empty()) ioError_ = std::string(what) + ": " + std::strerror(err);
    throw Iex::IoExc(ioError_);
  }

  static constexpr uint64_t kWritebackBytes = uint64_t(4) << 20;

  AtomicFile& atomic_;
  std::FILE* file_;
  uint64_t position_ = 0;
  uint64_t written_back_ = 0;  // bytes before it were handed to the kernel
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
    if (channel.type != ExrPixelType::Float && channel.type != ExrPixelType::Half)
      return fail("channel \"" + channel.name + "\": float planes are stored as float or half");
    if (!seen.insert(channel.name).second) {
      return fail("channel \"" + channel.name + "\" is listed twice");
    }
  }
  return {};
}

Status validateOptions(const std::filesystem::path& path, const ExrWriteOptions& options) {
  if (options.threads < 0)
    return makeError(ErrorKind::Usage, path.string() + ": a negative thread count");
  if (!exrCompression(imfCompression(options.compression)) ||
      *exrCompression(imfCompression(options.compression)) != options.compression)
    return makeError(ErrorKind::Usage, path.string() + ": unknown EXR compression " +
                                           std::to_string(int(options.compression)));
  return {};
}

Imath::Box2i box(const PixelRect& r) { return Imath::Box2i({r.x0, r.y0}, {r.x1 - 1, r.y1 - 1}); }

Imf::PixelType imfType(ExrPixelType t) {
  switch (t) {
    case ExrPixelType::Uint: return Imf::UINT;
    case ExrPixelType::Half: return Imf::HALF;
    case ExrPixelType::Float: break;
  }
  return Imf::FLOAT;
}

// One channel to write: its type in the file, the type and address of the
// pixel at `origin` in memory, and strides. OpenEXR converts float memory
// to a half channel itself.
struct Source {
  std::string name;
  Imf::PixelType file_type;
  Imf::PixelType memory_type;
  const void* origin_pixel;
  Imath::V2i origin;
  size_t x_stride, y_stride;
};

// One part of a file: its name (empty for a single-part file) and channels.
struct PartSources {
  std::string name;
  std::vector<Source> sources;
};

// OpenEXR compresses on its process-wide thread pool (a task per block,
// run inline when the pool is empty). The writers grow it to the largest
// count a caller asked for and never shrink it, since another write may be
// using it; each file's own count bounds its blocks in flight.
int exrThreads(int threads) {
  static std::mutex mutex;
  const int wanted = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  std::lock_guard<std::mutex> lock(mutex);
  if (wanted > 1 && Imf::globalThreadCount() < wanted) Imf::setGlobalThreadCount(wanted);
  return wanted > 1 ? wanted : 0;
}

Imf::Header partHeader(const PixelRect& display, const PixelRect& data, const PartSources& part,
                       const ExrWriteOptions& options) {
  // y grows downward in EXR too. With display == data this is
  // Imf::Header(width, height).
  Imf::Header header(box(display), box(data));
  header.compression() = imfCompression(options.compression);
  header.lineOrder() = Imf::INCREASING_Y;
  addExrAttributes(header, options.attributes);
  for (const Source& s : part.sources) header.channels().insert(s.name, Imf::Channel(s.file_type));
  if (!part.name.empty()) {
    header.setName(part.name);
    header.setType(Imf::SCANLINEIMAGE);
  }
  return header;
}

Imf::FrameBuffer frameBuffer(const PixelRect& data, const PartSources& part) {
  Imf::FrameBuffer frame;
  for (const Source& s : part.sources) {
    frame.insert(s.name, Imf::Slice::Make(s.memory_type, s.origin_pixel, s.origin,
                                          int64_t(s.y_stride / s.x_stride),
                                          int64_t(data.y1) - s.origin.y, s.x_stride, s.y_stride));
  }
  return frame;
}

// OpenEXR writes a channel only from memory of its own type: the float
// planes stored as half are converted here first (rounded to nearest, as
// Imath::half does), on the frame's threads, for the data window only.
class HalfPlanes {
 public:
  void convert(const PixelRect& data, std::vector<PartSources>& parts, int threads) {
    const size_t w = size_t(data.width()), h = size_t(data.height());
    std::vector<Source*> todo;
    for (PartSources& part : parts)
      for (Source& s : part.sources)
        if (s.file_type == Imf::HALF && s.memory_type == Imf::FLOAT) todo.push_back(&s);
    if (todo.empty()) return;
    planes_.resize(todo.size());
    for (std::vector<Imath::half>& p : planes_) p.resize(w * h);
    auto rows = [&](size_t i, size_t y) {
      const Source& s = *todo[i];
      const auto* src = static_cast<const unsigned char*>(s.origin_pixel) +
                        size_t(data.y0 - s.origin.y + int(y)) * s.y_stride +
                        size_t(data.x0 - s.origin.x) * s.x_stride;
      Imath::half* dst = planes_[i].data() + y * w;
      for (size_t x = 0; x < w; ++x) {
        float v;
        std::memcpy(&v, src + x * s.x_stride, sizeof v);
        dst[x] = Imath::half(v);
      }
    };
    const size_t n = todo.size() * h;
    auto all = [&] {
      tbb::parallel_for(size_t(0), n, [&](size_t k) { rows(k / h, k % h); });
    };
    if (threads == 1) {
      for (size_t k = 0; k < n; ++k) rows(k / h, k % h);
    } else {
      tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
      arena.execute(all);
    }
    for (size_t i = 0; i < todo.size(); ++i) {
      Source& s = *todo[i];
      s.memory_type = Imf::HALF;
      s.origin_pixel = planes_[i].data();
      s.origin = Imath::V2i(data.x0, data.y0);
      s.x_stride = sizeof(Imath::half);
      s.y_stride = sizeof(Imath::half) * w;
    }
  }

 private:
  std::vector<std::vector<Imath::half>> planes_;
};

// Every EXR this library writes: increasing y, the header's defaults but
// for the compression and the attributes. One unnamed part is a plain
// single-part file; named parts make a multi-part file.
Status writeImf(const std::filesystem::path& path, const PixelRect& display,
                const PixelRect& data, std::vector<PartSources> parts,
                const ExrWriteOptions& options) {
  HalfPlanes halves;
  halves.convert(data, parts, options.threads);
  Expected<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();

  FileStream stream(*file, path.string());
  try {
    // Uncompressed blocks are only copied: handing them to the pool costs
    // more in waking its threads than the copy itself.
    const int threads =
        options.compression == ExrCompression::None ? 0 : exrThreads(options.threads);
    if (parts.size() == 1 && parts[0].name.empty()) {
      Imf::OutputFile out(stream, partHeader(display, data, parts[0], options), threads);
      out.setFrameBuffer(frameBuffer(data, parts[0]));
      out.writePixels(data.height());
    } else {
      std::vector<Imf::Header> headers;
      for (const PartSources& part : parts)
        headers.push_back(partHeader(display, data, part, options));
      Imf::MultiPartOutputFile out(stream, headers.data(), int(headers.size()), false, threads);
      for (size_t i = 0; i < parts.size(); ++i) {
        Imf::OutputPart part(out, int(i));
        part.setFrameBuffer(frameBuffer(data, parts[i]));
        part.writePixels(data.height());
      }
    }
  } catch (const std::exception& e) {
    return file->error(stream.ioError().empty() ? e.what() : stream.ioError());
  } catch (...) {
    return file->error("unknown error from OpenEXR");
  }
  if (!stream.ioError().empty()) return file->error(stream.ioError());
  return commitOrDefer(std::move(*file), options.pending);
}

Status checkWindow(const std::filesystem::path& path, int width, int height, const PixelRect& r) {
  if (r.empty() || r.x0 < 0 || r.y0 < 0 || r.x1 > width || r.y1 > height) {
    return makeError(ErrorKind::Usage,
                     path.string() + ": data window " + std::to_string(r.x0) + "," +
                         std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
                         std::to_string(r.y1) + " is empty or outside the " +
                         std::to_string(width) + "x" + std::to_string(height) + " frame");
  }
  return {};
}

std::vector<Source> frameSources(int width, const std::vector<ImageChannel>& channels) {
  std::vector<Source> sources;
  const size_t row_bytes = sizeof(float) * static_cast<size_t>(width);
  for (const ImageChannel& channel : channels) {
    sources.push_back({channel.name, imfType(channel.type), Imf::FLOAT, channel.data,
                       Imath::V2i(0, 0), sizeof(float), row_bytes});
  }
  return sources;
}

}  // namespace

std::optional<ExrCompression> parseExrCompression(std::string_view name) {
  for (ExrCompression c : {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips,
                           ExrCompression::Zip, ExrCompression::Piz, ExrCompression::Dwaa,
                           ExrCompression::Dwab}) {
    if (name == exrCompressionName(c)) return c;
  }
  return std::nullopt;
}

std::string_view exrCompressionName(ExrCompression c) {
  switch (c) {
    case ExrCompression::None: return "none";
    case ExrCompression::Rle: return "rle";
    case ExrCompression::Zips: return "zips";
    case ExrCompression::Zip: return "zip";
    case ExrCompression::Piz: return "piz";
    case ExrCompression::Dwaa: return "dwaa";
    case ExrCompression::Dwab: return "dwab";
  }
  return "unknown";
}

Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels, const ExrWriteOptions& options) {
  return writeExr(path, width, height, channels, PixelRect{0, 0, width, height}, options);
}

Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels, const PixelRect& data_window,
                const ExrWriteOptions& options) {
  if (Status valid = validate(path, width, height, channels); !valid) return valid;
  if (Status valid = validateOptions(path, options); !valid) return valid;
  if (Status valid = checkWindow(path, width, height, data_window); !valid) return valid;
  return writeImf(path, PixelRect{0, 0, width, height}, data_window,
                  {PartSources{"", frameSources(width, channels)}}, options);
}

Status writeExrParts(const std::filesystem::path& path, int width, int height,
                     const std::vector<ExrPartChannels>& parts, const PixelRect& data_window,
                     const ExrWriteOptions& options) {
  if (parts.empty()) return makeError(ErrorKind::Usage, path.string() + ": no parts to write");
  std::set<std::string> names;
  std::vector<PartSources> sources;
  for (const ExrPartChannels& part : parts) {
    if (part.name.empty() || !names.insert(part.name).second)
      return makeError(ErrorKind::Usage,
                       path.string() + ": part name \"" + part.name + "\" is empty or given twice");
    if (Status valid = validate(path, width, height, part.channels); !valid) return valid;
    sources.push_back({part.name, frameSources(width, part.channels)});
  }
  if (Status valid = validateOptions(path, options); !valid) return valid;
  if (Status valid = checkWindow(path, width, height, data_window); !valid) return valid;
  return writeImf(path, PixelRect{0, 0, width, height}, data_window, sources, options);
}

Status writeExrImage(const std::filesystem::path& path, const ExrImage& image, int threads) {
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Usage, path.string() + ": " + problem);
  };
  const PixelRect& d = image.data_window;
  const PixelRect& w = image.display_window;
  if (d.empty() || w.empty()) return fail("an empty data or display window");
  if (image.channels.empty()) return fail("no channels to write");
  ExrWriteOptions options;
  options.compression = image.compression;
  options.threads = threads;
  options.attributes = image.attributes;
  if (Status valid = validateOptions(path, options); !valid) return valid;
  std::set<std::string> seen;
  PartSources part;
  const size_t pixels = size_t(d.width()) * size_t(d.height());
  for (const ExrChannelPixels& c : image.channels) {
    if (c.name.empty() || !seen.insert(c.name).second)
      return fail("a channel without a name or listed twice");
    const size_t size = c.type == ExrPixelType::Half ? 2 : 4;
    if (c.bytes.size() != pixels * size)
      return fail("channel \"" + c.name + "\" does not hold the data window's pixels");
    part.sources.push_back({c.name, imfType(c.type), imfType(c.type), c.bytes.data(),
                            Imath::V2i(d.x0, d.y0), size, size * size_t(d.width())});
  }
  return writeImf(path, w, d, {part}, options);
}

}  // namespace tessera
