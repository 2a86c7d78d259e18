// PNG output: linear RGB x 2^exposure, tone mapped (output/tonemap.h), sRGB
// encoded, 8 or 16 bits. Written here rather than through libpng so that
// the rows are converted, filtered and deflated in parallel strips
// (output/zlib_strips.h) that join into the one zlib stream PNG holds.

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/large_array.h"
#include "output/atomic_file.h"
#include "output/display_transform.h"
#include "output/png_filter.h"
#include "output/srgb_quantize.h"
#include "output/tonemap.h"
#include "output/zlib_strips.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

// About 256 KiB of row bytes per strip: enough for deflate's 32 KiB window
// to matter little, small enough to spread a frame over the threads. Set by
// the image alone, so the bytes never depend on the thread count.
constexpr std::size_t kStripBytes = std::size_t{1} << 18;

struct PngJob {
  int width = 0, height = 0;
  const float* planes[3] = {nullptr, nullptr, nullptr};
  double scale = 1.0;  // 2^exposure
  Tonemap tonemap = Tonemap::Neutral;
  int bits = 8;
  PngFilter filter = PngFilter::Up;
  int level = 1;
  int strategy = Z_DEFAULT_STRATEGY;  // zlib's
  std::size_t row_bytes = 0;  // width * 3 * bits / 8
  Isa isa = Isa::Scalar;      // the 8-bit display transform's kernel
};

// Row y of the display image: display transform, sRGB, quantized (16-bit
// samples big-endian, as PNG stores them). The 8-bit rows go through
// output/display_transform.h's kernels (the same bytes from each).
void encodeRow(const PngJob& job, int y, unsigned char* out) {
  const std::size_t offset = std::size_t(y) * std::size_t(job.width);
  if (job.bits == 8) {
    displayRow8(job.isa, job.tonemap, job.scale, job.planes[0] + offset, job.planes[1] + offset,
                job.planes[2] + offset, std::size_t(job.width), out);
    return;
  }
  for (std::size_t x = 0; x < std::size_t(job.width); ++x) {
    const std::size_t i = offset + x;
    const glm::dvec3 mapped = displayColor(job.tonemap, job.scale, job.planes[0][i],
                                           job.planes[1][i], job.planes[2][i]);
    for (int c = 0; c < 3; ++c) {
      const int v = srgbQuantize16(mapped[c]);
      out[6 * x + 2 * std::size_t(c)] = static_cast<unsigned char>(v >> 8);
      out[6 * x + 2 * std::size_t(c) + 1] = static_cast<unsigned char>(v & 0xff);
    }
  }
}

// Rows [y0, y1): encoded (and the row above, which the filters read),
// filtered, deflated.
bool encodeStrip(const PngJob& job, int y0, int y1, bool last, DeflatedStrip& out,
                 std::string& error) {
  const std::size_t rb = job.row_bytes;
  const std::size_t rows = std::size_t(y1 - y0);
  // The thread's buffers, kept from strip to strip (every byte is written
  // before it is read): new zero-filled ones per strip were fresh memory.
  // In huge pages (core/large_array.h): 4 KiB pages were ~170 faults a PNG.
  thread_local LargeArray<unsigned char> raw(large::Accounting::Scratch),
      filtered(large::Accounting::Scratch);
  raw.resizeForOverwrite(2 * rb);
  filtered.resizeForOverwrite(rows * (rb + 1));
  unsigned char* previous = raw.data();
  unsigned char* current = raw.data() + rb;
  if (y0 > 0) encodeRow(job, y0 - 1, previous);
  for (int y = y0; y < y1; ++y) {
    encodeRow(job, y, current);
    filterPngRow(job.filter, current, y > 0 ? previous : nullptr, rb, std::size_t(job.bits / 8) * 3,
                 filtered.data() + std::size_t(y - y0) * (rb + 1));
    std::swap(previous, current);
  }
  return deflateStrip(filtered.data(), filtered.size(), job.level, job.strategy, last, out, error);
}

void putBe32(unsigned char* p, uint32_t v) {
  p[0] = static_cast<unsigned char>(v >> 24);
  p[1] = static_cast<unsigned char>(v >> 16);
  p[2] = static_cast<unsigned char>(v >> 8);
  p[3] = static_cast<unsigned char>(v);
}

// Writes PNG chunks to the file; the first failure's errno is kept.
class ChunkWriter {
 public:
  explicit ChunkWriter(std::FILE* file) : file_(file) {}

  void raw(const void* data, std::size_t size) {
    if (err_ == 0 && std::fwrite(data, 1, size, file_) != size) err_ = errno != 0 ? errno : EIO;
  }

  // A chunk of the pieces' bytes, in order.
  void chunk(const char type[4], std::initializer_list<std::pair<const unsigned char*, std::size_t>>
                                     pieces) {
    std::size_t length = 0;
    for (const auto& [data, size] : pieces) length += size;
    unsigned char head[8];
    putBe32(head, uint32_t(length));
    std::memcpy(head + 4, type, 4);
    uLong crc = crc32(0L, head + 4, 4);
    raw(head, 8);
    for (const auto& [data, size] : pieces) {
      if (size == 0) continue;
      crc = crc32_z(crc, data, size);
      raw(data, size);
    }
    unsigned char tail[4];
    putBe32(tail, uint32_t(crc));
    raw(tail, 4);
  }

  int error() const { return err_; }

 private:
  std::FILE* file_;
  int err_ = 0;
};

// IHDR, then sRGB with the gAMA and cHRM values the PNG specification
// (11.3.3.5) recommends beside it, for decoders that ignore sRGB.
void writeHeader(ChunkWriter& w, const PngJob& job) {
  static const unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  w.raw(kSignature, 8);
  unsigned char ihdr[13];
  putBe32(ihdr, uint32_t(job.width));
  putBe32(ihdr + 4, uint32_t(job.height));
  ihdr[8] = static_cast<unsigned char>(job.bits);
  ihdr[9] = 2;  // RGB
  ihdr[10] = ihdr[11] = ihdr[12] = 0;  // deflate, adaptive filtering, no interlace
  w.chunk("IHDR", {{ihdr, 13}});
  const unsigned char intent = 0;  // perceptual
  w.chunk("sRGB", {{&intent, 1}});
  unsigned char gama[4];
  putBe32(gama, 45455);
  w.chunk("gAMA", {{gama, 4}});
  static const uint32_t kChrm[8] = {31270, 32900, 64000, 33000, 30000, 60000, 15000, 6000};
  unsigned char chrm[32];
  for (int i = 0; i < 8; ++i) putBe32(chrm + 4 * i, kChrm[i]);
  w.chunk("cHRM", {{chrm, 32}});
}

}  // namespace

float linearToSrgb(float linear) { return static_cast<float>(srgbEncode(linear)); }

float srgbToLinear(float encoded) {
  const double x = encoded;
  const double linear = x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
  return static_cast<float>(linear);
}

std::optional<PngFilter> parsePngFilter(std::string_view name) {
  if (name == "none") return PngFilter::None;
  if (name == "sub") return PngFilter::Sub;
  if (name == "up") return PngFilter::Up;
  if (name == "average") return PngFilter::Average;
  if (name == "paeth") return PngFilter::Paeth;
  if (name == "adaptive") return PngFilter::Adaptive;
  return std::nullopt;
}

std::string_view pngFilterName(PngFilter filter) {
  switch (filter) {
    case PngFilter::None: return "none";
    case PngFilter::Sub: return "sub";
    case PngFilter::Up: return "up";
    case PngFilter::Average: return "average";
    case PngFilter::Paeth: return "paeth";
    case PngFilter::Adaptive: break;
  }
  return "adaptive";
}

Status writePng(const std::filesystem::path& path, int width, int height, const float* r,
                const float* g, const float* b, const DisplaySettings& display,
                const PngWriteOptions& options) {
  auto usage = [&](const std::string& problem) {
    return makeError(ErrorKind::Usage, path.string() + ": " + problem);
  };
  if (width <= 0 || height <= 0) {
    return usage("image size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is not positive");
  }
  if (r == nullptr || g == nullptr || b == nullptr) return usage("an RGB plane has no data");
  if (!std::isfinite(display.exposure)) return usage("exposure is not a finite number");
  if (display.bits != 8 && display.bits != 16)
    return usage("PNG bit depth " + std::to_string(display.bits) + " is not 8 or 16");
  switch (display.tonemap) {
    case Tonemap::None:
    case Tonemap::Neutral:
    case Tonemap::Reinhard:
    case Tonemap::Aces:
      break;
    default:
      return usage("unknown tone-mapping operator " +
                   std::to_string(static_cast<int>(display.tonemap)));
  }
  if (options.zlib_level < 0 || options.zlib_level > 9)
    return usage("zlib level " + std::to_string(options.zlib_level) + " is not 0..9");
  switch (options.filter) {
    case PngFilter::None:
    case PngFilter::Sub:
    case PngFilter::Up:
    case PngFilter::Average:
    case PngFilter::Paeth:
    case PngFilter::Adaptive:
      break;
    default:
      return usage("unknown PNG filter " + std::to_string(static_cast<int>(options.filter)));
  }
  if (options.threads < 0) return usage("a negative thread count");
  // PNG sizes are 31-bit; a row's bytes must fit zlib's counts.
  if (width > (1 << 24) || height > (1 << 24))
    return usage("image size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is too large for a PNG");

  PngJob job;
  job.width = width;
  job.height = height;
  job.planes[0] = r;
  job.planes[1] = g;
  job.planes[2] = b;
  job.scale = std::exp2(static_cast<double>(display.exposure));
  job.tonemap = display.tonemap;
  job.bits = display.bits;
  job.filter = options.filter;
  job.level = options.zlib_level;
  // Filtered rows deflate best as run lengths at 8 bits (18% smaller than
  // Z_FILTERED on the default scene, as fast) and with Z_FILTERED's short
  // matches at 16 (RLE is 60% larger there): bench/results/output.md.
  if (options.filter != PngFilter::None) job.strategy = display.bits == 8 ? Z_RLE : Z_FILTERED;
  job.row_bytes = std::size_t(width) * 3 * std::size_t(display.bits / 8);
  job.isa = displayRowIsa();

  const int strip_rows =
      int(std::max<std::size_t>(1, std::min<std::size_t>(std::size_t(height),
                                                         kStripBytes / (job.row_bytes + 1))));
  const int strips = (height + strip_rows - 1) / strip_rows;
  std::vector<DeflatedStrip> deflated(static_cast<std::size_t>(strips));
  std::vector<std::string> errors(static_cast<std::size_t>(strips));
  std::atomic<bool> good{true};
  auto run = [&] {
    tbb::parallel_for(0, strips, [&](int s) {
      const int y0 = s * strip_rows, y1 = std::min(height, y0 + strip_rows);
      if (!encodeStrip(job, y0, y1, s == strips - 1, deflated[std::size_t(s)],
                       errors[std::size_t(s)]))
        good = false;
    });
  };
  if (options.threads == 1) {
    for (int s = 0; s < strips; ++s) {
      const int y0 = s * strip_rows, y1 = std::min(height, y0 + strip_rows);
      if (!encodeStrip(job, y0, y1, s == strips - 1, deflated[std::size_t(s)],
                       errors[std::size_t(s)]))
        good = false;
    }
  } else {
    tbb::task_arena arena(options.threads > 0 ? options.threads
                                              : tbb::task_arena::automatic);
    arena.execute(run);
  }
  if (!good) {
    for (const std::string& e : errors)
      if (!e.empty()) return makeError(ErrorKind::Resource, path.string() + ": " + e);
  }

  Expected<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();
  ChunkWriter w(file->stream());
  writeHeader(w, job);
  // One IDAT per strip (the zlib header in the first, the Adler-32 after
  // the last): IDAT boundaries carry no meaning.
  unsigned char header[2];
  zlibHeader(job.level, header);
  unsigned char trailer[4];
  putBe32(trailer, uint32_t(combinedAdler(deflated)));
  for (int s = 0; s < strips; ++s) {
    const DeflatedStrip& d = deflated[std::size_t(s)];
    w.chunk("IDAT", {{header, s == 0 ? 2u : 0u},
                     {d.bytes.data(), d.bytes.size()},
                     {trailer, s == strips - 1 ? 4u : 0u}});
  }
  w.chunk("IEND", {});
  if (w.error() != 0) return file->error(std::string("cannot write: ") + std::strerror(w.error()));
  return commitOrDefer(std::move(*file), options.pending);
}

}  // namespace tessera
