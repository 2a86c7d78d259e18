#include <tessera/plane.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/huge_pages.h"

namespace tessera::detail {
namespace {

constexpr size_t kHugePage = large::kHugePageBytes;
// Below this, one thread fills faster than tasks can be spawned.
constexpr size_t kParallelBytes = size_t(1) << 20;

int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool allZeroBytes(const void* p, size_t n) {
  const unsigned char* b = static_cast<const unsigned char*>(p);
  return std::all_of(b, b + n, [](unsigned char c) { return c == 0; });
}

}  // namespace

PlaneMemory allocatePlane(size_t bytes) {
  const large::Block b = large::allocate(bytes, false);
  return PlaneMemory{b.data, b.zeroed};
}

void freePlane(void* p) { large::release(p); }

void touchPlane(void* dst, size_t bytes, bool zeroed) {
  // A reused block was faulted in by its last user.
  if (zeroed) large::firstTouch(dst, bytes, true);
}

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

void fillPlane(void* dst, const void* src, size_t elem_size, size_t count, bool fresh,
               bool zeroed) {
  if (count == 0) return;
  if (fresh && zeroed && allZeroBytes(src, elem_size)) {  // already the value: touch only
    large::firstTouch(dst, count * elem_size, true);
    return;
  }
  // Filling fresh memory is its first touch: the time is counted as such.
  const int64_t t0 = fresh && zeroed ? nowNs() : 0;
  auto fill = [&](size_t begin, size_t end) {
    fillRange(static_cast<char*>(dst), src, elem_size, begin, end);
  };
  if (count * elem_size < kParallelBytes) {
    fill(0, count);
  } else {
    const size_t grain = kHugePage / elem_size;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, grain),
                      [&](const tbb::blocked_range<size_t>& r) { fill(r.begin(), r.end()); });
  }
  if (t0) large::addFirstTouchTime(nowNs() - t0);
}

void copyPlane(void* dst, const void* src, size_t bytes) {
  if (bytes) std::memcpy(dst, src, bytes);
}

}  // namespace tessera::detail
