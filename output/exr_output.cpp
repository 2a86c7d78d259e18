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

}  // namespace

Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels) {
  if (Status valid = validate(path, width, height, channels); !valid) return valid;
  Expected<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();

  FileStream stream(file->stream(), path.string());
  try {
    // Data and display window (0,0)-(w-1,h-1); y grows downward in EXR too.
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.lineOrder() = Imf::INCREASING_Y;
    Imf::FrameBuffer frame;
    const std::size_t rowBytes = sizeof(float) * static_cast<std::size_t>(width);
    for (const ImageChannel& channel : channels) {
      header.channels().insert(channel.name, Imf::Channel(Imf::FLOAT));
      // Slice wants char*, but OutputFile only reads through it.
      char* base = const_cast<char*>(reinterpret_cast<const char*>(channel.data));
      frame.insert(channel.name, Imf::Slice(Imf::FLOAT, base, sizeof(float), rowBytes));
    }
    ensureExrThreadPool();
    Imf::OutputFile out(stream, header, Imf::globalThreadCount());
    out.setFrameBuffer(frame);
    out.writePixels(height);
  } catch (const std::exception& e) {
    return file->error(stream.ioError().empty() ? e.what() : stream.ioError());
  } catch (...) {
    return file->error("unknown error from OpenEXR");
  }
  if (!stream.ioError().empty()) return file->error(stream.ioError());
  return file->commit();
}

}  // namespace tessera
