#include "core/huge_pages.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <new>
#include <string>
#include <unordered_map>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace tessera::large {
namespace {

constexpr size_t kPage = 4096;
constexpr size_t kCacheLine = 64;
constexpr size_t kSlabBytes = 4 * kHugePageBytes;
constexpr int kClassCount = 9;  // 4 KiB .. 1 MiB
static_assert(kLargeBytes << (kClassCount - 1) == kSlabClassMax);
// Above this a first touch is split into 2 MiB tasks.
constexpr size_t kParallelTouchBytes = 2 * kHugePageBytes;

int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

size_t roundUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

int classOf(size_t bytes) {  // bytes in [kLargeBytes, kSlabClassMax]
  return std::bit_width((bytes - 1) / kLargeBytes);
}
size_t classBytes(int c) { return kLargeBytes << c; }

// The mode from the environment and the kernel.
PageMode detectMode() {
  if (const char* env = std::getenv("TESSERA_HUGE_PAGES")) {
    const std::string v(env);
    if (v == "0" || v == "off" || v == "no" || v == "false") return PageMode::Plain;
  }
  if (FILE* f = std::fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r")) {
    char line[128] = {};
    const bool read = std::fgets(line, sizeof line, f) != nullptr;
    std::fclose(f);
    if (read && std::strstr(line, "[never]")) return PageMode::Plain;
  }
  return PageMode::Huge;
}

std::atomic<int> g_mode{-1};  // -1: not detected yet

struct Mapping {
  void* base;
  size_t length;
};

// A range mapped zero-filled; in Huge mode 2 MiB aligned and madvised.
// Null when the kernel refuses.
// An own mapping's last huge page is asked for only when the block uses at
// least this much of it (else it is marked for 4 KiB pages): a first write anywhere in a huge page faults in all
// 2 MiB (1.5-3.3 ms where the host must supply the memory again, 130 us
// where it need not), 4 KiB pages cost 10-20 us or 1-2 us each. A 2.06 MiB
// vertex array's 64 KiB tail took a whole second huge page.
constexpr size_t kHugeTailBytes = size_t(256) << 10;

// Of an own mapping for `bytes`, the leading part given huge pages.
size_t hugePart(size_t bytes, size_t length) {
  const size_t whole = bytes / kHugePageBytes * kHugePageBytes;
  return bytes - whole >= kHugeTailBytes ? length : whole;
}

// `huge` (a multiple of 2 MiB, at most length): the leading part marked for
// huge pages; the rest keeps 4 KiB pages.
Mapping mapRange(size_t length, PageMode mode, size_t huge) {
  if (mode == PageMode::Plain) {
    void* p = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    return p == MAP_FAILED ? Mapping{nullptr, 0} : Mapping{p, length};
  }
  // Over-map by a huge page, then trim both ends to the aligned range.
  const size_t over = length + kHugePageBytes;
  void* p = mmap(nullptr, over, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return {nullptr, 0};
  const uintptr_t start = reinterpret_cast<uintptr_t>(p);
  const uintptr_t aligned = roundUp(start, kHugePageBytes);
  if (aligned > start) munmap(p, aligned - start);
  const uintptr_t end = start + over, used_end = aligned + length;
  if (end > used_end) munmap(reinterpret_cast<void*>(used_end), end - used_end);
  void* base = reinterpret_cast<void*>(aligned);
  if (huge > 0 && madvise(base, huge, MADV_HUGEPAGE) != 0) {
    // No huge pages for this process (a kernel without THP, a seccomp
    // filter): this mapping keeps 4 KiB pages, and so will later ones.
    g_mode.store(int(PageMode::Plain), std::memory_order_relaxed);
  }
  // The rest in 4 KiB pages even where THP is "always" (best effort).
  if (huge < length) madvise(static_cast<char*>(base) + huge, length - huge, MADV_NOHUGEPAGE);
  return {base, length};
}

struct Slab {
  size_t length = 0;
  size_t live = 0;  // blocks handed out and not freed
};

struct BlockInfo {
  size_t bytes;
  int size_class;   // -1: an own mapping (of `bytes`)
  uintptr_t slab;   // the slab's base, for a class block
};

// All state behind one mutex: allocations are few (tens per frame, a few
// per PNG and per decoded image) and each is far costlier than the lock.
struct Allocator {
  std::mutex mutex;
  std::map<uintptr_t, Slab> slabs;  // by base
  uintptr_t carve_slab = 0, carve_next = 0, carve_end = 0;
  std::vector<void*> free_blocks[kClassCount];
  std::unordered_map<void*, BlockInfo> live;
  uint64_t mapped = 0;

  std::atomic<uint64_t> blocks{0}, bytes{0}, fresh_bytes{0};
  std::atomic<int64_t> alloc_ns{0}, touch_ns{0};

  // Unmaps slab `base` if nothing in it is live; its free blocks leave the lists.
  void dropIfEmpty(uintptr_t base) {
    auto it = slabs.find(base);
    if (it == slabs.end() || it->second.live != 0) return;
    const uintptr_t end = base + it->second.length;
    for (std::vector<void*>& list : free_blocks) {
      std::erase_if(list, [&](void* p) {
        const uintptr_t a = reinterpret_cast<uintptr_t>(p);
        return a >= base && a < end;
      });
    }
    munmap(reinterpret_cast<void*>(base), it->second.length);
    mapped -= it->second.length;
    if (carve_slab == base) carve_slab = carve_next = carve_end = 0;
    slabs.erase(it);
  }
};

Allocator& allocator() {
  static Allocator* a = new Allocator;  // never destroyed: blocks may outlive statics
  return *a;
}

}  // namespace

PageMode pageMode() {
  int m = g_mode.load(std::memory_order_relaxed);
  if (m < 0) {
    m = int(detectMode());
    int expected = -1;
    if (!g_mode.compare_exchange_strong(expected, m)) m = expected;
  }
  return PageMode(m);
}

void setPageMode(PageMode mode) { g_mode.store(int(mode), std::memory_order_relaxed); }
void resetPageMode() { g_mode.store(int(detectMode()), std::memory_order_relaxed); }

Block allocate(size_t bytes, bool touch, Accounting accounting) {
  const bool counted = accounting == Accounting::Frame;
  if (bytes == 0) bytes = 1;
  if (bytes < kLargeBytes) {
    const size_t rounded = roundUp(bytes, kCacheLine);
    void* p = std::aligned_alloc(kCacheLine, rounded);
    if (!p) throw std::bad_alloc();
    return Block{p, rounded, false};
  }
  const int64_t t0 = nowNs();
  Allocator& a = allocator();
  const PageMode mode = pageMode();
  Block block;
  {
    std::lock_guard lock(a.mutex);
    if (bytes <= kSlabClassMax) {
      const int c = classOf(bytes);
      const size_t size = classBytes(c);
      uintptr_t slab = 0;
      if (!a.free_blocks[c].empty()) {
        block = Block{a.free_blocks[c].back(), size, false};
        a.free_blocks[c].pop_back();
        slab = std::prev(a.slabs.upper_bound(reinterpret_cast<uintptr_t>(block.data)))->first;
      } else {
        uintptr_t at = roundUp(a.carve_next, size);
        if (a.carve_slab == 0 || at + size > a.carve_end) {
          const uintptr_t old = a.carve_slab;
          a.carve_slab = a.carve_next = a.carve_end = 0;
          if (old) a.dropIfEmpty(old);  // emptied while being carved
          const Mapping m = mapRange(kSlabBytes, mode, kSlabBytes);
          if (!m.base) throw std::bad_alloc();
          a.mapped += m.length;
          a.carve_slab = reinterpret_cast<uintptr_t>(m.base);
          a.carve_next = a.carve_slab;
          a.carve_end = a.carve_slab + m.length;
          a.slabs[a.carve_slab] = Slab{m.length, 0};
          at = a.carve_next;
        }
        a.carve_next = at + size;
        block = Block{reinterpret_cast<void*>(at), size, true};
        slab = a.carve_slab;
        if (counted) a.fresh_bytes.fetch_add(size, std::memory_order_relaxed);
      }
      ++a.slabs[slab].live;
      a.live[block.data] = BlockInfo{size, c, slab};
    } else {
      const size_t length = roundUp(bytes, mode == PageMode::Huge ? kHugePageBytes : kPage);
      const Mapping m = mapRange(length, mode, hugePart(bytes, length));
      if (!m.base) throw std::bad_alloc();
      a.mapped += m.length;
      block = Block{m.base, m.length, true};
      a.live[block.data] = BlockInfo{m.length, -1, 0};
      if (counted) a.fresh_bytes.fetch_add(m.length, std::memory_order_relaxed);
    }
  }
  if (!counted) return block;  // and not touched: scratch faults in as it is used
  a.blocks.fetch_add(1, std::memory_order_relaxed);
  a.bytes.fetch_add(block.bytes, std::memory_order_relaxed);
  a.alloc_ns.fetch_add(nowNs() - t0, std::memory_order_relaxed);
  if (touch) firstTouch(block.data, bytes, block.zeroed);
  return block;
}

void* allocateOrNull(size_t bytes, Accounting accounting) noexcept {
  try {
    return allocate(bytes, /*touch=*/false, accounting).data;
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

void release(void* data) {
  if (!data) return;
  Allocator& a = allocator();
  std::lock_guard lock(a.mutex);
  const auto it = a.live.find(data);
  if (it == a.live.end()) {  // from the heap
    std::free(data);
    return;
  }
  const BlockInfo info = it->second;
  a.live.erase(it);
  if (info.size_class < 0) {
    munmap(data, info.bytes);
    a.mapped -= info.bytes;
    return;
  }
  a.free_blocks[info.size_class].push_back(data);
  Slab& slab = a.slabs[info.slab];
  --slab.live;
  if (slab.live == 0 && info.slab != a.carve_slab) a.dropIfEmpty(info.slab);
}

void firstTouch(void* data, size_t bytes, bool zeroed) {
  if (!data || bytes == 0) return;
  const int64_t t0 = nowNs();
  volatile char* const base = static_cast<char*>(data);
  // Rewrites the byte it finds (zero in fresh memory): a write fault maps
  // the page, a read would only map the shared zero page.
  auto touch = [&](size_t begin, size_t end) {
    for (size_t off = begin; off < end; off += kPage) {
      if (zeroed) {
        base[off] = 0;
      } else {
        base[off] = base[off];
      }
    }
  };
  if (bytes < kParallelTouchBytes) {
    touch(0, bytes);
  } else {
    // One task per huge page; isolated, so that while it waits this thread
    // runs none of the caller's other tasks (which may hold thread-local
    // scratch that they are in the middle of using).
    const size_t pages = (bytes + kHugePageBytes - 1) / kHugePageBytes;
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, pages, 1),
                        [&](const tbb::blocked_range<size_t>& r) {
                          touch(r.begin() * kHugePageBytes,
                                std::min(bytes, r.end() * kHugePageBytes));
                        });
    });
  }
  addFirstTouchTime(nowNs() - t0);
}

void addFirstTouchTime(int64_t ns) {
  allocator().touch_ns.fetch_add(ns, std::memory_order_relaxed);
}

Counters counters() {
  Allocator& a = allocator();
  Counters c;
  c.blocks = a.blocks.load(std::memory_order_relaxed);
  c.bytes = a.bytes.load(std::memory_order_relaxed);
  c.fresh_bytes = a.fresh_bytes.load(std::memory_order_relaxed);
  c.alloc_ns = a.alloc_ns.load(std::memory_order_relaxed);
  c.touch_ns = a.touch_ns.load(std::memory_order_relaxed);
  return c;
}

void trimCache() {
  Allocator& a = allocator();
  std::lock_guard lock(a.mutex);
  a.carve_slab = a.carve_next = a.carve_end = 0;
  std::vector<uintptr_t> bases;
  for (const auto& [base, slab] : a.slabs) {
    if (slab.live == 0) bases.push_back(base);
  }
  for (uintptr_t base : bases) a.dropIfEmpty(base);
}

uint64_t mappedBytes() {
  Allocator& a = allocator();
  std::lock_guard lock(a.mutex);
  return a.mapped;
}

}  // namespace tessera::large
