#include "output/png_filter.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>

namespace tessera {
namespace {

// The PNG filter type bytes.
enum : unsigned char { kNone = 0, kSub = 1, kUp = 2, kAverage = 3, kPaeth = 4 };

unsigned char paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<unsigned char>(a);
  return static_cast<unsigned char>(pb <= pc ? b : c);
}

// One filter type over the row; the upper row of the first row is zeros.
void apply(unsigned char type, const unsigned char* row, const unsigned char* prev,
           std::size_t n, std::size_t bpp, unsigned char* out) {
  out[0] = type;
  unsigned char* d = out + 1;
  for (std::size_t i = 0; i < n; ++i) {
    const int x = row[i];
    const int a = i >= bpp ? row[i - bpp] : 0;
    const int b = prev ? prev[i] : 0;
    const int c = prev && i >= bpp ? prev[i - bpp] : 0;
    int predicted = 0;
    switch (type) {
      case kSub: predicted = a; break;
      case kUp: predicted = b; break;
      case kAverage: predicted = (a + b) / 2; break;
      case kPaeth: predicted = paeth(a, b, c); break;
      default: break;
    }
    d[i] = static_cast<unsigned char>(x - predicted);
  }
}

// None, Sub and Up without the per-byte switch and neighbour tests: each
// byte depends on the input only, so the loops vectorize. The same bytes as
// apply's.
void applyNone(const unsigned char* row, std::size_t n, unsigned char* out) {
  out[0] = kNone;
  std::copy_n(row, n, out + 1);  // not memcpy: row may be null when n is 0
}
void applySub(const unsigned char* row, std::size_t n, std::size_t bpp, unsigned char* out) {
  out[0] = kSub;
  unsigned char* const d = out + 1;
  const std::size_t head = bpp < n ? bpp : n;
  for (std::size_t i = 0; i < head; ++i) d[i] = row[i];
  for (std::size_t i = head; i < n; ++i) d[i] = static_cast<unsigned char>(row[i] - row[i - bpp]);
}
void applyUp(const unsigned char* row, const unsigned char* prev, std::size_t n,
             unsigned char* out) {
  out[0] = kUp;
  if (prev == nullptr) {  // the first row: the row above is zeros
    std::copy_n(row, n, out + 1);
    return;
  }
  unsigned char* const d = out + 1;
  for (std::size_t i = 0; i < n; ++i) d[i] = static_cast<unsigned char>(row[i] - prev[i]);
}

// One filter type over the row: the plain loops where there are ones.
void applyFast(unsigned char type, const unsigned char* row, const unsigned char* prev,
               std::size_t n, std::size_t bpp, unsigned char* out) {
  switch (type) {
    case kNone: return applyNone(row, n, out);
    case kSub: return applySub(row, n, bpp, out);
    case kUp: return applyUp(row, prev, n, out);
    default: return apply(type, row, prev, n, bpp, out);
  }
}

uint64_t cost(const unsigned char* filtered, std::size_t n) {
  uint64_t sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int v = filtered[i];
    sum += uint64_t(v < 128 ? v : 256 - v);
  }
  return sum;
}

// PngFilter::Adaptive with `filter_as` (apply or applyFast) for each type:
// every type into `out` in turn, the best kept (Paeth last, so ties go to
// the earlier, cheaper type and only a better one is computed again).
template <class FilterAs>
void adaptive(FilterAs filter_as, const unsigned char* row, const unsigned char* prev,
              std::size_t n, std::size_t bpp, unsigned char* out) {
  uint64_t best = std::numeric_limits<uint64_t>::max();
  unsigned char best_type = kNone;
  for (unsigned char type = kNone; type <= kPaeth; ++type) {
    filter_as(type, row, prev, n, bpp, out);
    const uint64_t c = cost(out + 1, n);
    if (c < best) {
      best = c;
      best_type = type;
    }
  }
  if (best_type != kPaeth) filter_as(best_type, row, prev, n, bpp, out);
}

// The filter type byte of a fixed filter (PngFilter's order is the PNG's).
unsigned char typeOf(PngFilter filter) { return static_cast<unsigned char>(filter); }
static_assert(int(PngFilter::None) == kNone && int(PngFilter::Sub) == kSub &&
              int(PngFilter::Up) == kUp && int(PngFilter::Average) == kAverage &&
              int(PngFilter::Paeth) == kPaeth);

}  // namespace

void filterPngRowReference(PngFilter filter, const unsigned char* row,
                           const unsigned char* previous, std::size_t row_bytes, std::size_t bpp,
                           unsigned char* out) {
  if (filter == PngFilter::Adaptive) return adaptive(apply, row, previous, row_bytes, bpp, out);
  apply(typeOf(filter), row, previous, row_bytes, bpp, out);
}

void filterPngRow(PngFilter filter, const unsigned char* row, const unsigned char* previous,
                  std::size_t row_bytes, std::size_t bpp, unsigned char* out) {
  if (filter == PngFilter::Adaptive) return adaptive(applyFast, row, previous, row_bytes, bpp, out);
  applyFast(typeOf(filter), row, previous, row_bytes, bpp, out);
}

}  // namespace tessera
