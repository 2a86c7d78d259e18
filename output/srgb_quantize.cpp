#include "output/srgb_quantize.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace tessera {
namespace {

// Clamped to [0, 1], NaN to 0.
double unit(double x) { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

// Doubles in [0, 1] order like their bit patterns, so bisecting the bits
// finds the exact smallest double at which the code changes.
uint64_t bitsOf(double x) {
  uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
double doubleOf(uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// A bucket of [0, 1] holds at most one threshold (their spacing is at
// least 1 / (255 * 12.92) = 3.0e-4, at the linear toe, wider than a bucket's
// 2.4e-4), so the code is the bucket's first code or the next: no branch.
constexpr int kBuckets = 4096;

struct Thresholds {
  // t[k - 1]: the smallest x in [0, 1] with srgbQuantize8Reference(x) >= k;
  // t[255] = 2, above every input, ends the walk.
  std::array<double, 256> t;
  // The code at each bucket's lower end, x = b / kBuckets.
  std::array<unsigned char, kBuckets> first;
  Thresholds() {
    for (int k = 1; k <= 255; ++k) {
      uint64_t lo = bitsOf(0.0), hi = bitsOf(1.0);  // code(lo) < k <= code(hi)
      while (hi - lo > 1) {
        const uint64_t mid = lo + (hi - lo) / 2;
        if (srgbQuantize8Reference(doubleOf(mid)) >= k) hi = mid; else lo = mid;
      }
      t[size_t(k - 1)] = doubleOf(hi);
    }
    t[255] = 2.0;
    for (int b = 0; b < kBuckets; ++b) {
      const double lo = double(b) / kBuckets;
      first[size_t(b)] =
          static_cast<unsigned char>(std::upper_bound(t.begin(), t.end() - 1, lo) - t.begin());
    }
  }
};

}  // namespace

double srgbEncode(double x) {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

int srgbQuantize8Reference(double x) {
  return int(std::lround(255.0 * std::clamp(srgbEncode(unit(x)), 0.0, 1.0)));
}

int srgbQuantize16(double x) {
  return int(std::lround(65535.0 * std::clamp(srgbEncode(unit(x)), 0.0, 1.0)));
}

int srgbQuantize8(double x) {
  static const Thresholds table;
  const double v = unit(x);
  // v * kBuckets rounds at most to the next bucket's start, whose first code
  // then still counts only thresholds <= v: clamp to the bucket below.
  int b = std::min(kBuckets - 1, int(v * kBuckets));
  if (double(b) / kBuckets > v) --b;
  const int code = table.first[size_t(b)];
  return code + int(table.t[size_t(code)] <= v);
}

}  // namespace tessera
