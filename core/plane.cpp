#include "core/plane.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cstdlib>
#include <new>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace tessera::detail {
namespace {

constexpr size_t kCacheLine = 64;
constexpr size_t kHugePage = size_t(2) << 20;
// Below this, one thread fills faster than tasks can be spawned.
constexpr size_t kParallelBytes = size_t(1) << 20;

}  // namespace

void* allocatePlane(size_t bytes) {
  const size_t align = bytes >= kHugePage ? kHugePage : kCacheLine;
  const size_t rounded = (bytes + align - 1) / align * align;  // aligned_alloc's rule
  void* p = std::aligned_alloc(align, rounded);
  if (!p) throw std::bad_alloc();
  if (align == kHugePage) madvise(p, rounded, MADV_HUGEPAGE);  // a hint; failure is harmless
  return p;
}

void freePlane(void* p) { std::free(p); }

namespace {

// Fills [begin, end) of an array of T; a typed loop the compiler turns into
// vector stores (a memcpy of elem_size bytes per element was a library
// call per pixel: 45M calls for a fresh 1080p G-buffer).
template <class T> void fillTyped(void* dst, const void* src, size_t begin, size_t end) {
  T value;
  std::memcpy(&value, src, sizeof(T));
  T* const out = static_cast<T*>(dst);
  std::fill(out + begin, out + end, value);
}

}  // namespace

void fillPlane(void* dst, const void* src, size_t elem_size, size_t count) {
  auto fill = [&](size_t begin, size_t end) {
    switch (elem_size) {
      case 1: fillTyped<uint8_t>(dst, src, begin, end); return;
      case 2: fillTyped<uint16_t>(dst, src, begin, end); return;
      case 4: fillTyped<uint32_t>(dst, src, begin, end); return;
      case 8: fillTyped<uint64_t>(dst, src, begin, end); return;
      default: {
        char* out = static_cast<char*>(dst);
        for (size_t i = begin; i < end; ++i) std::memcpy(out + i * elem_size, src, elem_size);
      }
    }
  };
  if (count * elem_size < kParallelBytes) {
    fill(0, count);
    return;
  }
  const size_t grain = kHugePage / elem_size;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, grain),
                    [&](const tbb::blocked_range<size_t>& r) { fill(r.begin(), r.end()); });
}

void copyPlane(void* dst, const void* src, size_t bytes) {
  if (bytes) std::memcpy(dst, src, bytes);
}

}  // namespace tessera::detail
