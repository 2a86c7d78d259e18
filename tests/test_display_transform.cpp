// The 8-bit display transform's AVX-512 kernel against its scalar reference
// (output/display_transform.h), byte for byte: random values over every
// magnitude with NaN, infinities, negatives and denormals; every sRGB
// threshold and its neighbouring doubles; peaks at and beside the neutral
// operator's start of compression; every operator at several exposures;
// row widths that are not multiples of the kernel's 8 lanes; and whole PNG
// files written through either path.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/isa.h"
#include "output/display_transform.h"
#include "output/display_transform_kernel.h"
#include "output/srgb_quantize.h"
#include "output/tonemap.h"
#include "temp_dir_test.h"
#include <tessera/image_output.h>

namespace tessera {
namespace {

namespace fs = std::filesystem;

constexpr Tonemap kOperators[] = {Tonemap::None, Tonemap::Neutral, Tonemap::Reinhard,
                                  Tonemap::Aces};
// 2^exposure for exposures from very dark to very bright, and 1.
const double kScales[] = {std::exp2(-30.0), std::exp2(-3.3), 0.5, 1.0, std::exp2(0.37),
                          2.0, std::exp2(4.1), std::exp2(40.0)};

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

#define SKIP_WITHOUT_AVX512()                                                           \
  if (!isaAvailable(Isa::Avx512))                                                       \
  GTEST_SKIP() << "no AVX-512 kernel here (built without TESSERA_SIMD, not x86-64, or " \
                  "this CPU lacks AVX-512F)"

struct Row {
  std::vector<float> r, g, b;
  std::size_t size() const { return r.size(); }
  void push(float x, float y, float z) {
    r.push_back(x);
    g.push_back(y);
    b.push_back(z);
  }
};

std::string describe(const Row& row, std::size_t x) {
  return "pixel " + std::to_string(x) + " (" + std::to_string(row.r[x]) + ", " +
         std::to_string(row.g[x]) + ", " + std::to_string(row.b[x]) + ")";
}

uint64_t bitsOf(double x) {
  uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

// Before quantization, the kernel's display colours are displayColor's
// bits: far stricter than the bytes, which a last-bit difference changes
// only beside a threshold.
void expectSameColors(const Row& row, Tonemap op, double scale) {
#if TESSERA_TEST_HAVE_DISPLAY_AVX512
  for (std::size_t x0 = 0; x0 + 8 <= row.size(); x0 += 8) {
    double got[24];
    displayColors8Avx512(op, scale, row.r.data() + x0, row.g.data() + x0, row.b.data() + x0, got);
    for (std::size_t lane = 0; lane < 8; ++lane) {
      const std::size_t x = x0 + lane;
      const glm::dvec3 want = displayColor(op, scale, row.r[x], row.g[x], row.b[x]);
      for (int c = 0; c < 3; ++c) {
        if (bitsOf(want[c]) != bitsOf(got[8 * c + int(lane)])) {
          ADD_FAILURE() << tonemapName(op) << " scale " << scale << ": " << describe(row, x)
                        << " channel " << c << ": scalar " << want[c] << ", kernel "
                        << got[8 * c + int(lane)];
          return;
        }
      }
    }
  }
#else
  (void)row, (void)op, (void)scale;
#endif
}

// The kernel's bytes equal the reference's, and it writes nothing past 3n;
// its colours equal displayColor's.
void expectSameBytes(const Row& row, Tonemap op, double scale) {
  expectSameColors(row, op, scale);
  const std::size_t n = row.size();
  std::vector<unsigned char> want(3 * n), got(3 * n + 64, 0xa5);
  displayRow8Scalar(op, scale, row.r.data(), row.g.data(), row.b.data(), n, want.data());
  displayRow8(Isa::Avx512, op, scale, row.r.data(), row.g.data(), row.b.data(), n, got.data());
  for (std::size_t i = 0; i < 3 * n; ++i) {
    if (want[i] != got[i]) {
      ADD_FAILURE() << tonemapName(op) << " scale " << scale << " width " << n << ": "
                    << describe(row, i / 3) << " channel " << i % 3 << ": scalar "
                    << int(want[i]) << ", kernel " << int(got[i]);
      return;
    }
  }
  for (std::size_t i = 3 * n; i < got.size(); ++i)
    ASSERT_EQ(got[i], 0xa5) << "the kernel wrote byte " << i << " of a " << n << "-pixel row";
}

void expectSameBytesEverywhere(const Row& row) {
  for (Tonemap op : kOperators)
    for (double scale : kScales) expectSameBytes(row, op, scale);
}

// Floats of either sign over every binade (denormals included), with NaN,
// infinities, zeros and the extremes mixed in.
float randomValue(std::mt19937& rng) {
  static const float kSpecial[] = {kNan, -kNan, kInf, -kInf, 0.0f, -0.0f,
                                   std::numeric_limits<float>::max(),
                                   std::numeric_limits<float>::denorm_min(),
                                   -std::numeric_limits<float>::denorm_min(),
                                   std::numeric_limits<float>::min(), 1.0f, 0.5f};
  std::uniform_int_distribution<int> kind(0, 15);
  const int k = kind(rng);
  if (k == 0) return kSpecial[std::uniform_int_distribution<std::size_t>(0, std::size(kSpecial) - 1)(rng)];
  if (k == 1) {  // any bit pattern: denormals, NaN payloads, everything
    const uint32_t bits = uint32_t(rng());
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  const float magnitude = std::exp2(std::uniform_real_distribution<float>(-150.0f, 128.0f)(rng));
  const float near_one = std::uniform_real_distribution<float>(0.0f, 4.0f)(rng);  // the display range
  const float v = k < 9 ? near_one : magnitude;
  return k % 5 == 0 ? -v : v;
}

Row randomRow(std::size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  Row row;
  for (std::size_t x = 0; x < n; ++x) row.push(randomValue(rng), randomValue(rng), randomValue(rng));
  return row;
}

TEST(DisplayTransform, KernelEqualsScalarOnRandomValuesOfEveryMagnitude) {
  SKIP_WITHOUT_AVX512();
  for (uint32_t seed = 1; seed <= 8; ++seed) expectSameBytesEverywhere(randomRow(4096, seed));
}

TEST(DisplayTransform, KernelEqualsScalarAtEverySrgbThreshold) {
  SKIP_WITHOUT_AVX512();
  const Srgb8Table& table = srgb8Table();
  // Exactly at each threshold and the doubles beside it: 1 * scale is the
  // display value itself under the clamp-only operator (the thresholds are
  // doubles no float reaches), with halves and quarters of it beside.
  for (int k = 0; k < 255; ++k) {
    double x = table.t[std::size_t(k)];
    for (int step = 0; step < 3; ++step) x = std::nextafter(x, 0.0);
    for (int step = 0; step < 7; ++step, x = std::nextafter(x, 2.0)) {
      Row row;
      for (float f : {1.0f, 0.5f, 0.25f, 2.0f, 1.0f, 0.125f, 1.0f, 4.0f, 1.0f})
        row.push(f, 1.0f, f);
      std::vector<unsigned char> want(3 * row.size());
      displayRow8Scalar(Tonemap::None, x, row.r.data(), row.g.data(), row.b.data(), row.size(),
                        want.data());
      ASSERT_EQ(int(want[1]), srgbQuantize8Reference(x)) << "the reference itself, x " << x;
      expectSameBytes(row, Tonemap::None, x);
      expectSameBytes(row, Tonemap::Reinhard, x);
    }
  }
  // The floats nearest each threshold, through every operator and exposure.
  Row row;
  for (int k = 0; k < 255; ++k) {
    float f = float(table.t[std::size_t(k)]);
    for (int step = 0; step < 2; ++step) f = std::nextafter(f, 0.0f);
    for (int step = 0; step < 5; ++step, f = std::nextafter(f, 2.0f)) row.push(f, f * 0.5f, 1.0f - f);
  }
  expectSameBytesEverywhere(row);
}

TEST(DisplayTransform, KernelEqualsScalarAtTheNeutralStartOfCompression) {
  SKIP_WITHOUT_AVX512();
  constexpr double ks = kNeutralStartCompression;
  // Peak = 1 * scale = ks exactly and the doubles beside it, the peak in
  // each channel in turn, the others below it, equal to it or zero.
  double scale = ks;
  for (int step = 0; step < 4; ++step) scale = std::nextafter(scale, 0.0);
  for (int step = 0; step < 9; ++step, scale = std::nextafter(scale, 1.0)) {
    Row row;
    for (float other : {0.0f, 0.5f, 0.999f, 1.0f, -1.0f, kNan}) {
      row.push(1.0f, other, 0.25f);
      row.push(other, 1.0f, other);
      row.push(0.25f, other, 1.0f);
    }
    for (Tonemap op : kOperators) expectSameBytes(row, op, scale);
  }
  // Floats beside ks at scale 1, and a sweep across the compressed range.
  Row row;
  float f = float(ks);
  for (int step = 0; step < 16; ++step) f = std::nextafter(f, 0.0f);
  for (int step = 0; step < 33; ++step, f = std::nextafter(f, 2.0f)) {
    row.push(f, 0.3f, 0.0f);
    row.push(0.1f, f, f);
  }
  for (int i = 0; i <= 2000; ++i) {
    const float v = float(ks) * std::exp2(float(i) / 100.0f);  // ks .. ks * 2^20
    row.push(v, v * 0.7f, v * 0.01f);
  }
  for (Tonemap op : kOperators) expectSameBytes(row, op, 1.0);
}

TEST(DisplayTransform, KernelEqualsScalarAtWidthsBesideTheVectorWidth) {
  SKIP_WITHOUT_AVX512();
  for (std::size_t n : {1u, 2u, 7u, 8u, 9u, 15u, 16u, 17u, 1920u, 1921u})
    expectSameBytesEverywhere(randomRow(n, uint32_t(100 + n)));
}

TEST(DisplayTransform, WritePngUsesTheKernelWhereTheCpuHasIt) {
  EXPECT_EQ(displayRowIsa(), isaAvailable(Isa::Avx512) ? Isa::Avx512 : Isa::Scalar);
  forceScalarDisplayRows(true);
  EXPECT_EQ(displayRowIsa(), Isa::Scalar);
  forceScalarDisplayRows(false);
}

using DisplayTransformPng = TempDirTest;

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_F(DisplayTransformPng, KernelWritesTheScalarPathsFileByteForByte) {
  SKIP_WITHOUT_AVX512();
  const int w = 1921, h = 41;
  const Row image = randomRow(std::size_t(w) * std::size_t(h), 77);
  for (Tonemap op : kOperators) {
    for (float exposure : {-2.0f, 0.0f, 1.5f}) {
      DisplaySettings display;
      display.tonemap = op;
      display.exposure = exposure;
      std::string files[2];
      for (int scalar = 0; scalar < 2; ++scalar) {
        forceScalarDisplayRows(scalar == 1);
        const fs::path path = dir_ / ("out" + std::to_string(scalar) + ".png");
        const Status s = writePng(path, w, h, image.r.data(), image.g.data(), image.b.data(),
                                  display);
        forceScalarDisplayRows(false);
        ASSERT_TRUE(s) << s.error().message;
        files[scalar] = readBytes(path);
      }
      ASSERT_GT(files[0].size(), 100u);
      EXPECT_TRUE(files[0] == files[1]) << tonemapName(op) << " exposure " << exposure;
    }
  }
}

}  // namespace
}  // namespace tessera
