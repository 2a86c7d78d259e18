// The allocator of every large buffer of a frame (G-buffer and image planes,
// the vertex stage's arrays, the bins, the light lists): memory mapped in
// 2 MiB-aligned ranges marked for transparent huge pages, first touched in
// parallel on the calling oneTBB arena's threads.
//
// Why: on the virtual machines we measure on, a page fault costs ~24 us, so
// first touching 64 MB in 4 KiB pages took ~390 ms (and two threads faulted
// no faster); in 2 MiB pages the same 64 MB took ~15 ms. A small buffer is
// no exception: a 640x360 G-buffer is 22 planes of 0.9 MB, each under a
// huge page, and faulted in 4 KiB pages cost more than the whole render.
//
// Sizes:
//   under kLargeBytes (4 KiB)    the ordinary heap (aligned_alloc)
//   up to kSlabClassMax (1 MiB)  a power-of-two size class, carved from
//                                8 MiB huge-page slabs; a freed block is
//                                kept for the next one of its class, and a
//                                slab whose blocks are all free (other than
//                                the one being carved) is unmapped
//   larger                       its own mapping, rounded up to 2 MiB,
//                                unmapped when freed; its last 2 MiB keep
//                                4 KiB pages when the block uses less than
//                                256 KiB of them (a huge page is faulted in
//                                whole at its first write)
// Fresh memory is zero (it comes from mmap); a reused slab block is not, and
// Block::zeroed says which, so no caller clears memory that is zero already.
//
// Fallback: where huge pages cannot be had (THP "never", madvise failing)
// the same mappings get 4 KiB pages, page aligned. TESSERA_HUGE_PAGES=0 (or
// off/no/false) in the environment forces that, and setPageMode() does for
// tests; the pixels never depend on it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tessera::large {

// From one page up: the heap's 4 KiB-paged growth cost ~200 faults a
// frame in per-tile and per-chunk arrays of 4-64 KiB (12-15 us each here).
inline constexpr size_t kLargeBytes = size_t(4) << 10;
inline constexpr size_t kSlabClassMax = size_t(1) << 20;
inline constexpr size_t kHugePageBytes = size_t(2) << 20;

enum class PageMode {
  Huge,   // MADV_HUGEPAGE on 2 MiB-aligned mappings
  Plain,  // 4 KiB pages: the fallback
};

// The mode new allocations get: Plain when TESSERA_HUGE_PAGES says so, when
// /sys/kernel/mm/transparent_hugepage/enabled is [never], or after madvise
// failed once; else Huge.
PageMode pageMode();
// Forces a mode for the allocations that follow (tests); blocks already
// allocated keep theirs and are freed correctly.
void setPageMode(PageMode mode);
// Reads the environment and the kernel again (undoes setPageMode).
void resetPageMode();

struct Block {
  void* data = nullptr;
  size_t bytes = 0;     // usable, at least what was asked for
  bool zeroed = false;  // every byte is zero (fresh from the kernel)
};

// What a block is for, in counters(): a frame's buffer, counted (a frame's
// RenderStats::alloc_bytes is their difference), or a thread's scratch
// kept for the life of the process (the resolve's tile entries, the tile
// bounds' accumulators, a PNG encoder's zlib state), not counted: which
// threads of the pool work for a renderer, and so when their scratch is
// first allocated, is the pool's choice, not the frame's.
enum class Accounting { Frame, Scratch };

// At least `bytes` (> 0), 64-byte aligned (2 MiB when the block has its own
// huge-page mapping). With `touch`, every page of the first `bytes` is
// first touched here, in parallel above a few MiB: that is when the kernel
// faults it in. Throws std::bad_alloc when the memory cannot be had.
Block allocate(size_t bytes, bool touch, Accounting accounting = Accounting::Frame);
// allocate(bytes, false, accounting)'s memory, or null where it throws: for
// C libraries' allocation hooks (stb_image, zlib), which expect null.
void* allocateOrNull(size_t bytes, Accounting accounting = Accounting::Frame) noexcept;
// Frees a block of allocate() (null: nothing). Safe from any thread.
void release(void* data);

// Writes one byte of every 4 KiB page of [data, data + bytes) (zeros where
// zeroed: the contents do not change), in parallel inside the caller's
// oneTBB arena when large, isolated so no outer task runs meanwhile; the
// time goes to Counters::touch_ns.
void firstTouch(void* data, size_t bytes, bool zeroed);
// Adds time a caller spent first touching a fresh block itself (a fill).
void addFirstTouchTime(int64_t ns);

// Process-wide totals since start of the Frame blocks; a frame reports the
// difference.
struct Counters {
  uint64_t blocks = 0;      // large blocks handed out (fresh or reused)
  uint64_t bytes = 0;       // their usable bytes
  uint64_t fresh_bytes = 0; // of which newly mapped (not a reused slab block)
  int64_t alloc_ns = 0;     // in allocate(): mapping and carving (touch excluded)
  int64_t touch_ns = 0;     // first touches, and the fills counted as first touch
};
Counters counters();

// Unmaps every slab whose blocks are all free, the one being carved too: a
// benchmark of first frames calls it between frames, so that each faults
// its memory in as a fresh process would.
void trimCache();

// Bytes mapped for slabs and own mappings now (tests: a freed block returns).
uint64_t mappedBytes();

}  // namespace tessera::large
