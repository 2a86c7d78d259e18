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

Srgb8Table makeTable() {
  Srgb8Table table;
  for (int k = 1; k <= 255; ++k) {
    uint64_t lo = bitsOf(0.0), hi = bitsOf(1.0);  // code(lo) < k <= code(hi)
    while (hi - lo > 1) {
      const uint64_t mid = lo + (hi - lo) / 2;
      if (srgbQuantize8Reference(doubleOf(mid)) >= k) hi = mid; else lo = mid;
    }
    table.t[size_t(k - 1)] = doubleOf(hi);
  }
  table.t[255] = 2.0;
  for (int b = 0; b < Srgb8Table::kBuckets; ++b) {
    const double lo = double(b) / Srgb8Table::kBuckets;
    table.first[size_t(b)] = static_cast<unsigned char>(
        std::upper_bound(table.t.begin(), table.t.end() - 1, lo) - table.t.begin());
  }
  return table;
}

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

const Srgb8Table& srgb8Table() {
  static const Srgb8Table table = makeTable();
  return table;
}

}  // namespace tessera
