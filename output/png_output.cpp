// PNG output: linear RGB x 2^exposure, tone mapped (output/tonemap.h), sRGB
// encoded, 8 or 16 bits.

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "output/atomic_file.h"
#include "output/tonemap.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

// Everything the libpng callbacks and encodePng touch. Plain data only:
// libpng errors longjmp past encodePng's frame, where no destructor may be due.
struct PngJob {
  std::FILE* file;
  int width;
  int height;
  const float* planes[3];
  double scale;        // 2^exposure
  Tonemap tonemap;
  int bits;            // 8 or 16
  unsigned char* row;  // width * 3 * bits / 8 bytes, owned by the caller
  int writeErrno;      // errno of the first failed write, 0 if none
  char message[256];   // libpng's error text
  char warning[256];   // its last warning, which often says what the error means
};

// The sRGB transfer function in double: at 16 bits, float's rounding of the
// encoded value would move some samples by one step.
double srgbEncode(double x) {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

// One pixel of the row: display transform, sRGB, quantized (16-bit samples
// big-endian, as PNG stores them).
void encodePixel(const PngJob& job, std::size_t index, unsigned char* out) {
  const glm::dvec3 mapped = displayColor(job.tonemap, job.scale, job.planes[0][index],
                                         job.planes[1][index], job.planes[2][index]);
  for (int c = 0; c < 3; ++c) {
    const double encoded = srgbEncode(mapped[c]);
    if (job.bits == 16) {
      const long v = std::lround(65535.0 * std::clamp(encoded, 0.0, 1.0));
      out[2 * c] = static_cast<unsigned char>(v >> 8);
      out[2 * c + 1] = static_cast<unsigned char>(v & 0xff);
    } else {
      out[c] = static_cast<unsigned char>(std::lround(255.0 * std::clamp(encoded, 0.0, 1.0)));
    }
  }
}

void onPngError(png_structp png, png_const_charp message) {
  auto* job = static_cast<PngJob*>(png_get_error_ptr(png));
  std::snprintf(job->message, sizeof(job->message), "%s", message);
  png_longjmp(png, 1);
}

void onPngWarning(png_structp png, png_const_charp message) {
  auto* job = static_cast<PngJob*>(png_get_error_ptr(png));
  std::snprintf(job->warning, sizeof(job->warning), "%s", message);
}

void onPngWrite(png_structp png, png_bytep data, png_size_t length) {
  auto* job = static_cast<PngJob*>(png_get_io_ptr(png));
  if (std::fwrite(data, 1, length, job->file) != length) {
    job->writeErrno = errno != 0 ? errno : EIO;
    png_error(png, "write failed");
  }
}

void onPngFlush(png_structp png) {
  auto* job = static_cast<PngJob*>(png_get_io_ptr(png));
  if (std::fflush(job->file) != 0) {
    job->writeErrno = errno != 0 ? errno : EIO;
    png_error(png, "write failed");
  }
}

// The setjmp frame: png and info are set before setjmp and never after, so
// they keep their values when an error jumps back here.
bool encodePng(PngJob* job) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, job, onPngError, onPngWarning);
  if (png == nullptr) {
    std::snprintf(job->message, sizeof(job->message), "cannot start libpng");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(job->message, sizeof(job->message), "cannot start libpng");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, job, onPngWrite, onPngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(job->width),
               static_cast<png_uint_32>(job->height), job->bits, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  const std::size_t width = static_cast<std::size_t>(job->width);
  const std::size_t pixel_bytes = 3 * static_cast<std::size_t>(job->bits / 8);
  for (int y = 0; y < job->height; ++y) {
    const std::size_t offset = static_cast<std::size_t>(y) * width;
    for (std::size_t x = 0; x < width; ++x) {
      encodePixel(*job, offset + x, job->row + pixel_bytes * x);
    }
    png_write_row(png, job->row);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

float linearToSrgb(float linear) {
  const double x = linear;
  const double encoded = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return static_cast<float>(encoded);
}

float srgbToLinear(float encoded) {
  const double x = encoded;
  const double linear = x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
  return static_cast<float>(linear);
}

Status writePng(const std::filesystem::path& path, int width, int height, const float* r,
                const float* g, const float* b, const DisplaySettings& display) {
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

  Expected<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();
  std::vector<unsigned char> row(3 * static_cast<std::size_t>(display.bits / 8) *
                                 static_cast<std::size_t>(width));
  PngJob job{};
  job.file = file->stream();
  job.width = width;
  job.height = height;
  job.planes[0] = r;
  job.planes[1] = g;
  job.planes[2] = b;
  job.scale = std::exp2(static_cast<double>(display.exposure));
  job.tonemap = display.tonemap;
  job.bits = display.bits;
  job.row = row.data();
  if (!encodePng(&job)) {
    if (job.writeErrno != 0) {
      return file->error(std::string("cannot write: ") + std::strerror(job.writeErrno));
    }
    std::string problem = std::string("libpng: ") + job.message;
    if (job.warning[0] != '\0') problem += std::string(" (") + job.warning + ")";
    return file->error(problem);
  }
  return file->commit();
}

}  // namespace tessera
