// sRGB encoding and quantization of display values in [0, 1], the last step
// of the PNG display transform: round(max * srgb(x)).
//
// The 8-bit path looks the code up instead of calling pow: the code is a
// non-decreasing function of x, so it is the number of the 255 thresholds
// (the smallest doubles reaching codes 1..255, found once by bisection over
// the reference itself) at or below x, bit-identical to the reference.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace tessera {

// The sRGB transfer function (IEC 61966-2-1) in double: at 16 bits float's
// rounding of the encoded value would move some samples by one step.
double srgbEncode(double x);

// The references: lround(255 * srgb(x)) and lround(65535 * srgb(x)), x
// clamped to [0, 1] (NaN: 0).
int srgbQuantize8Reference(double x);
int srgbQuantize16(double x);

// The lookup's tables. A bucket of [0, 1] holds at most one threshold
// (their spacing is at least 1 / (255 * 12.92) = 3.0e-4, at the linear toe,
// wider than a bucket's 2.4e-4), so the code is the bucket's first code or
// the next: no branch.
struct Srgb8Table {
  static constexpr int kBuckets = 4096;
  // t[k - 1]: the smallest x in [0, 1] with srgbQuantize8Reference(x) >= k;
  // t[255] = 2, above every input.
  std::array<double, 256> t;
  std::array<unsigned char, kBuckets> first;  // the code at x = b / kBuckets
};

// Built on first use, thread-safely.
const Srgb8Table& srgb8Table();

// srgbQuantize8Reference by threshold lookup: the code at the start of x's
// bucket, plus one if x reaches the next threshold. Inline: once per sample.
inline int srgbQuantize8(const Srgb8Table& table, double x) {
  const double v = x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0;  // NaN: 0
  // v * 4096 is exact (a power of two), so its floor is v's bucket.
  const int b = std::min(Srgb8Table::kBuckets - 1, int(v * Srgb8Table::kBuckets));
  const int code = table.first[size_t(b)];
  return code + int(table.t[size_t(code)] <= v);
}
inline int srgbQuantize8(double x) { return srgbQuantize8(srgb8Table(), x); }

}  // namespace tessera
