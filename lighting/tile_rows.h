// Moving one lighting tile's rows between the image-sized planes and the
// tile's scratch, at the speed of memory.
//
// A 16x16 tile touches one 64-byte line per plane and row: some 320 lines
// of the G-buffer and 64 of the image, each in a different 4 KiB page.
// Read tile by tile, the 1080p G-buffer took 3x as long as one streaming
// read (software prefetches two tiles ahead: still 2x), while touching
// each plane's band of 4 rows front to back and then reading the tiles from
// the cache took 1.5x (bench/results/lighting.md): the pass touches a
// band's lines that way first (lighting_pass.cpp's touchBand: the lines
// that show a primitive), then shades the band's tiles.
// The image is written once and not read back by the pass:
// its whole lines go out as streaming stores (no read for ownership, not
// kept in the cache), the partial lines at a row's ends as ordinary stores
// (storeRowStreaming here, the pattern bench_kernels measures; the pass's
// own writes are composeSpan's, lighting/shade_tile.h, in the kernel's ISA).
// streamFence() must follow a task's streaming stores before another
// thread may read them (they are weakly ordered).
//
// Without SSE2 (other architectures) or with TESSERA_NO_STREAMING_STORES
// defined, storeRowStreaming is a plain copy: the same values, the reference
// the tests compare it with (tests/test_tile_rows.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__) && !defined(TESSERA_NO_STREAMING_STORES)
#include <emmintrin.h>
#define TESSERA_STREAMING_STORES 1
#else
#define TESSERA_STREAMING_STORES 0
#endif

namespace tessera {

inline constexpr size_t kCacheLine = 64;
inline constexpr int kLineFloats = int(kCacheLine / sizeof(float));

// dst[0, length) = src[0, length). The whole 64-byte lines of dst go out as
// streaming stores, the bytes before the first and after the last as
// ordinary ones.
inline void storeRowStreaming(float* dst, const float* src, int length) {
#if TESSERA_STREAMING_STORES
  // Floats up to dst's first line boundary (a float* is 4-byte aligned).
  int head = int(((kCacheLine - (reinterpret_cast<uintptr_t>(dst) & (kCacheLine - 1))) &
                  (kCacheLine - 1)) / sizeof(float));
  if (head > length) head = length;
  if (head > 0) std::memcpy(dst, src, size_t(head) * sizeof(float));
  int i = head;
  for (; i + kLineFloats <= length; i += kLineFloats) {
    _mm_stream_ps(dst + i, _mm_loadu_ps(src + i));
    _mm_stream_ps(dst + i + 4, _mm_loadu_ps(src + i + 4));
    _mm_stream_ps(dst + i + 8, _mm_loadu_ps(src + i + 8));
    _mm_stream_ps(dst + i + 12, _mm_loadu_ps(src + i + 12));
  }
  if (i < length) std::memcpy(dst + i, src + i, size_t(length - i) * sizeof(float));
#else
  std::memcpy(dst, src, size_t(length) * sizeof(float));
#endif
}

// Orders this thread's streaming stores before its later stores (the end
// of a task, which another thread waits for).
inline void streamFence() {
#if TESSERA_STREAMING_STORES
  _mm_sfence();
#endif
}

}  // namespace tessera
