#include <tessera/plane.h>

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

// Fills elements [begin, end) with the value at src: one copy of it, then
// copies of the filled prefix, doubling. A memcpy per element was a library
// call per pixel (45M calls for a fresh 1080p G-buffer); these are a few
// dozen large ones, and memcpy is free of the aliasing questions a typed
// loop over another type's memory would raise.
void fillRange(char* dst, const void* src, size_t elem_size, size_t begin, size_t end) {
  if (begin >= end) return;
  char* const out = dst + begin * elem_size;
  const size_t total = (end - begin) * elem_size;
  std::memcpy(out, src, elem_size);
  for (size_t done = elem_size; done < total;) {
    const size_t n = std::min(done, total - done);
    std::memcpy(out + done, out, n);
    done += n;
  }
}

}  // namespace

void fillPlane(void* dst, const void* src, size_t elem_size, size_t count) {
  auto fill = [&](size_t begin, size_t end) {
    fillRange(static_cast<char*>(dst), src, elem_size, begin, end);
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
