// The PNG encoder: the 8-bit sRGB lookup against its pow reference, every
// filter and zlib level decoded by libpng to the values computed here, the
// strips of a tall image joined into one valid zlib stream, and the same
// bytes for any thread count.

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "temp_dir_test.h"
#include "output/png_filter.h"
#include "output/srgb_quantize.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

namespace fs = std::filesystem;

using PngEncoder = TempDirTest;

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// sRGB spelled out here, independent of the encoder.
double srgb(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

// Reinhard, c / (1 + c), then sRGB, quantized: the stored sample.
int expected(float linear, int bits) {
  const double c = std::isfinite(linear) && linear > 0 ? double(linear) : 0.0;
  const double max = bits == 16 ? 65535.0 : 255.0;
  return int(std::lround(max * srgb(c / (1.0 + c))));
}

struct Decoded {
  int width = 0, height = 0, bits = 0, color_type = -1;
  std::vector<int> samples;
};

bool decode(std::FILE* file, png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  return true;
}

// libpng's decoder (it checks the CRCs and the zlib stream's Adler-32).
Decoded readPng(const fs::path& path) {
  Decoded out;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    ADD_FAILURE() << "cannot open " << path;
    return out;
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (!decode(file, png, info)) {
    ADD_FAILURE() << "libpng failed on " << path;
  } else {
    out.width = int(png_get_image_width(png, info));
    out.height = int(png_get_image_height(png, info));
    out.bits = png_get_bit_depth(png, info);
    out.color_type = png_get_color_type(png, info);
    png_bytepp rows = png_get_rows(png, info);
    const int bytes = out.bits / 8;
    for (int y = 0; y < out.height; ++y)
      for (int i = 0; i < out.width * 3; ++i) {
        const png_bytep v = rows[y] + i * bytes;
        out.samples.push_back(bytes == 2 ? (v[0] << 8 | v[1]) : v[0]);
      }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(file);
  return out;
}

// The fast filters (None, Sub, Up without the per-byte switch, alone and in
// the adaptive choice) give the reference loop's bytes, for every row
// length, pixel size and first row.
TEST(PngFilterRows, EveryFilterEqualsTheByteByByteReference) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const std::size_t n : {0, 1, 2, 3, 5, 17, 63, 64, 65, 100, 1000, 5760}) {
    std::vector<unsigned char> row(n), prev(n), got(n + 1), want(n + 1);
    for (std::size_t i = 0; i < n; ++i) {
      row[i] = static_cast<unsigned char>(byte(rng));
      prev[i] = static_cast<unsigned char>(byte(rng));
    }
    for (const std::size_t bpp : {1, 2, 3, 4, 6, 8}) {
      for (const bool first : {true, false}) {
        for (PngFilter filter : {PngFilter::None, PngFilter::Sub, PngFilter::Up,
                                 PngFilter::Average, PngFilter::Paeth, PngFilter::Adaptive}) {
          const unsigned char* const above = first ? nullptr : prev.data();
          std::fill(got.begin(), got.end(), 0xAB);
          std::fill(want.begin(), want.end(), 0xCD);
          filterPngRow(filter, row.data(), above, n, bpp, got.data());
          filterPngRowReference(filter, row.data(), above, n, bpp, want.data());
          ASSERT_EQ(got, want) << pngFilterName(filter) << " n " << n << " bpp " << bpp
                               << (first ? " first row" : "");
        }
      }
    }
  }
}

TEST(SrgbQuantize, LookupEqualsThePowReferenceEverywhere) {
  // At and beside every code's threshold, where a lookup would go wrong.
  int checked = 0;
  for (int k = 1; k <= 255; ++k) {
    double lo = 0.0, hi = 1.0;  // bisect the reference for the threshold
    for (int i = 0; i < 200 && hi - lo > 0; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (mid == lo || mid == hi) break;
      (srgbQuantize8Reference(mid) >= k ? hi : lo) = mid;
    }
    double x = hi;
    for (int step = 0; step < 4; ++step) x = std::nextafter(x, 0.0);
    for (int step = 0; step < 8; ++step, x = std::nextafter(x, 2.0)) {
      ASSERT_EQ(srgbQuantize8(x), srgbQuantize8Reference(x)) << "code " << k << " x " << x;
      ++checked;
    }
  }
  // A dense sweep, the ends and what is outside [0, 1].
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(0.0, 1.0);
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 ? d(rng) : double(i) / 200000.0;
    ASSERT_EQ(srgbQuantize8(x), srgbQuantize8Reference(x)) << x;
  }
  for (double x : {0.0, 1.0, -1.0, 2.0, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity(), 1e-300})
    EXPECT_EQ(srgbQuantize8(x), srgbQuantize8Reference(x)) << x;
  EXPECT_EQ(srgbQuantize8(1.0), 255);
  EXPECT_EQ(srgbQuantize8(0.0), 0);
  EXPECT_GT(checked, 2000);
}

// A picture with smooth gradients, noise and flat runs: every filter's
// predictor sees every neighbour pattern.
struct Planes {
  int w, h;
  std::vector<float> r, g, b;
};

Planes picture(int w, int h) {
  Planes p{w, h, {}, {}, {}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> noise(0.0f, 4.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      p.r.push_back(float(x) / float(w) * 3.0f);
      p.g.push_back(x % 17 < 8 ? 0.2f : noise(rng));
      p.b.push_back(y % 3 == 0 ? 0.0f : float(y) / float(h) * 0.02f);  // the toe
    }
  return p;
}

Status writeIt(const fs::path& path, const Planes& p, int bits, PngFilter filter, int level,
               int threads) {
  DisplaySettings display;
  display.tonemap = Tonemap::Reinhard;
  display.bits = bits;
  PngWriteOptions o;
  o.filter = filter;
  o.zlib_level = level;
  o.threads = threads;
  return writePng(path, p.w, p.h, p.r.data(), p.g.data(), p.b.data(), display, o);
}

TEST_F(PngEncoder, EveryFilterAndLevelRoundTripsAtEightAndSixteenBits) {
  const Planes p = picture(61, 37);
  for (int bits : {8, 16}) {
    for (PngFilter filter : {PngFilter::None, PngFilter::Sub, PngFilter::Up, PngFilter::Average,
                             PngFilter::Paeth, PngFilter::Adaptive}) {
      for (int level : {0, 1, 6, 9}) {
        SCOPED_TRACE(std::to_string(bits) + " bits, " + std::string(pngFilterName(filter)) +
                     ", level " + std::to_string(level));
        const fs::path path = dir_ / "p.png";
        ASSERT_TRUE(writeIt(path, p, bits, filter, level, 2).ok());
        const Decoded d = readPng(path);
        ASSERT_EQ(d.width, p.w);
        ASSERT_EQ(d.height, p.h);
        EXPECT_EQ(d.bits, bits);
        EXPECT_EQ(d.color_type, PNG_COLOR_TYPE_RGB);
        ASSERT_EQ(d.samples.size(), size_t(3 * p.w * p.h));
        for (size_t i = 0; i < p.r.size(); ++i) {
          ASSERT_EQ(d.samples[3 * i], expected(p.r[i], bits)) << i;
          ASSERT_EQ(d.samples[3 * i + 1], expected(p.g[i], bits)) << i;
          ASSERT_EQ(d.samples[3 * i + 2], expected(p.b[i], bits)) << i;
        }
      }
    }
  }
}

// A frame of many strips (each about 256 KiB of rows) is one zlib stream
// that libpng inflates, with the same bytes on 1, 2 and 5 threads.
TEST_F(PngEncoder, StripsJoinIntoOneStreamWhateverTheThreadCount) {
  const Planes p = picture(700, 400);  // 2101 bytes a row at 8 bits: several strips
  std::string first;
  for (int bits : {8, 16}) {
    for (int threads : {1, 2, 5, 0}) {
      SCOPED_TRACE(std::to_string(bits) + " bits, threads " + std::to_string(threads));
      const fs::path path = dir_ / ("t" + std::to_string(threads) + ".png");
      ASSERT_TRUE(writeIt(path, p, bits, PngFilter::Paeth, 1, threads).ok());
      const std::string bytes = readBytes(path);
      if (threads == 1) {
        first = bytes;
        // More than one IDAT: the strips are really there.
        size_t idats = 0;
        for (size_t at = bytes.find("IDAT"); at != std::string::npos; at = bytes.find("IDAT", at + 4))
          ++idats;
        EXPECT_GT(idats, 2u);
        const Decoded d = readPng(path);
        ASSERT_EQ(d.samples.size(), size_t(3 * p.w * p.h));
        for (size_t i = 0; i < p.r.size(); i += 7) {
          ASSERT_EQ(d.samples[3 * i], expected(p.r[i], bits)) << i;
          ASSERT_EQ(d.samples[3 * i + 1], expected(p.g[i], bits)) << i;
          ASSERT_EQ(d.samples[3 * i + 2], expected(p.b[i], bits)) << i;
        }
      } else {
        EXPECT_TRUE(bytes == first) << "the bytes depend on the thread count";
      }
    }
  }
}

TEST_F(PngEncoder, BadOptionsAreUsageErrorsAndWriteNothing) {
  const Planes p = picture(4, 4);
  const fs::path path = dir_ / "x.png";
  for (int level : {-1, 10}) {
    const Status s = writeIt(path, p, 8, PngFilter::Up, level, 1);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
  }
  EXPECT_FALSE(writeIt(path, p, 8, static_cast<PngFilter>(9), 1, 1).ok());
  EXPECT_FALSE(writeIt(path, p, 8, PngFilter::Up, 1, -2).ok());
  EXPECT_TRUE(fs::is_empty(dir_));
  for (const char* n : {"none", "sub", "up", "average", "paeth", "adaptive"})
    EXPECT_EQ(pngFilterName(*parsePngFilter(n)), n);
  EXPECT_FALSE(parsePngFilter("best"));
}

}  // namespace
}  // namespace tessera
