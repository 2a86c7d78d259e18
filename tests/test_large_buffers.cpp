// The large-buffer allocator (core/huge_pages.h) and what is built on it:
// blocks are aligned, sized and zeroed as promised, freed blocks are reused
// or unmapped, huge pages are asked for (or, forced off, not), LargeArray
// behaves like std::vector, and renders are bit-identical with and without
// huge pages and from a fresh or a reused Renderer, which allocates nothing
// on a steady frame.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <tessera/gltf.h>
#include <tessera/renderer.h>

#include "frame_equality.h"
#include "core/huge_pages.h"
#include "core/large_array.h"

namespace tessera {
namespace {

const char* kRoom = TESSERA_SOURCE_DIR "/assets/default/room.gltf";
constexpr size_t kKiB = 1024, kMiB = 1024 * 1024;

// Restores the detected page mode when a test that forced one ends.
struct PageModeGuard {
  ~PageModeGuard() { large::resetPageMode(); }
};

bool allZero(const void* p, size_t n) {
  const unsigned char* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) {
    if (b[i] != 0) return false;
  }
  return true;
}

// The VmFlags line of the mapping in /proc/self/smaps that holds p: "hg"
// there is MADV_HUGEPAGE, as the kernel recorded it.
std::string vmFlagsOf(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const uintptr_t a = reinterpret_cast<uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    unsigned long lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2 && line.find(':') > line.find(' ')) {
      inside = a >= lo && a < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

bool hasFlag(const std::string& vmflags, const std::string& flag) {
  return (vmflags + " ").find(" " + flag + " ") != std::string::npos;
}

TEST(LargeBuffers, BlocksAreAlignedSizedAndZeroedAsPromised) {
  PageModeGuard guard;
  for (large::PageMode mode : {large::PageMode::Huge, large::PageMode::Plain}) {
    large::setPageMode(mode);
    for (size_t bytes : {size_t(1), size_t(100), 4 * kKiB - 1, 4 * kKiB, 4 * kKiB + 1, 8 * kKiB,
                         64 * kKiB - 1, 64 * kKiB, 100 * kKiB, kMiB, kMiB + 1, 3 * kMiB,
                         9 * kMiB + 5}) {
      const large::Block b = large::allocate(bytes, true);
      const std::string what = std::to_string(bytes) + " bytes, mode " + std::to_string(int(mode));
      ASSERT_NE(b.data, nullptr) << what;
      EXPECT_GE(b.bytes, bytes) << what;
      EXPECT_EQ(reinterpret_cast<uintptr_t>(b.data) % 64, 0u) << what;
      if (bytes >= large::kLargeBytes) {
        // A size class is aligned to its size; an own mapping to a huge page
        // (Huge) or a page (Plain).
        const size_t align = bytes <= large::kSlabClassMax ? b.bytes
                             : mode == large::PageMode::Huge ? large::kHugePageBytes
                                                             : size_t(4096);
        EXPECT_EQ(reinterpret_cast<uintptr_t>(b.data) % align, 0u) << what;
      }
      if (b.zeroed) {
        EXPECT_TRUE(allZero(b.data, b.bytes)) << what;
      }
      std::memset(b.data, 0xAB, b.bytes);  // all of it is ours to write
      large::release(b.data);
    }
  }
  large::release(nullptr);  // nothing
}

TEST(LargeBuffers, OwnMappingsAreFreshAndReturnedWhenFreed) {
  const uint64_t mapped = large::mappedBytes();
  const large::Block b = large::allocate(5 * kMiB, false);
  EXPECT_TRUE(b.zeroed);
  EXPECT_GE(large::mappedBytes(), mapped + 5 * kMiB);
  large::release(b.data);
  EXPECT_EQ(large::mappedBytes(), mapped);
}

TEST(LargeBuffers, AFreedClassBlockIsReusedAndNotClaimedZero) {
  const large::Block a = large::allocate(200 * kKiB, true);
  EXPECT_EQ(a.bytes, 256 * kKiB);  // the power-of-two class
  std::memset(a.data, 0x5A, a.bytes);
  large::release(a.data);
  const large::Block b = large::allocate(150 * kKiB, true);  // the same class
  EXPECT_EQ(b.data, a.data);
  EXPECT_FALSE(b.zeroed);
  // The first touch of a reused block leaves its bytes as they were.
  EXPECT_EQ(static_cast<unsigned char*>(b.data)[0], 0x5A);
  EXPECT_EQ(static_cast<unsigned char*>(b.data)[b.bytes - 1], 0x5A);
  large::release(b.data);
}

TEST(LargeBuffers, EmptySlabsAreUnmapped) {
  large::trimCache();
  const uint64_t mapped = large::mappedBytes();
  std::vector<void*> blocks;
  for (int i = 0; i < 40; ++i) blocks.push_back(large::allocate(512 * kKiB, false).data);
  EXPECT_GT(large::mappedBytes(), mapped);  // 20 MiB: several slabs
  for (void* p : blocks) large::release(p);
  large::trimCache();
  EXPECT_EQ(large::mappedBytes(), mapped);
}

TEST(LargeBuffers, HugePagesAreAskedForUnlessForcedOff) {
  PageModeGuard guard;
  large::setPageMode(large::PageMode::Huge);
  const large::Block huge = large::allocate(6 * kMiB, true);
  const large::Block slab = large::allocate(300 * kKiB, true);
  large::setPageMode(large::PageMode::Plain);
  const large::Block plain = large::allocate(6 * kMiB, true);
  const std::string hf = vmFlagsOf(huge.data), sf = vmFlagsOf(slab.data), pf = vmFlagsOf(plain.data);
  if (hf.empty()) {
    GTEST_SKIP() << "no /proc/self/smaps VmFlags here";
  } else {
    EXPECT_TRUE(hasFlag(hf, "hg")) << hf;
    EXPECT_TRUE(hasFlag(sf, "hg")) << sf;
    EXPECT_FALSE(hasFlag(pf, "hg")) << pf;
  }
  large::release(huge.data);
  large::release(slab.data);
  large::release(plain.data);
}

// An own mapping's last huge page only where the block uses 256 KiB of it
// or more: a small tail is faulted in 4 KiB pages, not as a whole 2 MiB.
TEST(LargeBuffers, ASmallTailKeepsSmallPages) {
  PageModeGuard guard;
  large::setPageMode(large::PageMode::Huge);
  const large::Block small_tail = large::allocate(2 * kMiB + 64 * kKiB, true);
  const large::Block large_tail = large::allocate(2 * kMiB + 512 * kKiB, true);
  const char* const s = static_cast<const char*>(small_tail.data);
  const char* const l = static_cast<const char*>(large_tail.data);
  const std::string head = vmFlagsOf(s), tail = vmFlagsOf(s + 2 * kMiB);
  const std::string whole_head = vmFlagsOf(l), whole_tail = vmFlagsOf(l + 2 * kMiB);
  EXPECT_EQ(small_tail.bytes, 4 * kMiB);  // the mapping is still whole huge pages
  EXPECT_TRUE(allZero(s, small_tail.bytes));
  if (head.empty()) {
    GTEST_SKIP() << "no /proc/self/smaps VmFlags here";
  } else {
    EXPECT_TRUE(hasFlag(head, "hg")) << head;
    EXPECT_FALSE(hasFlag(tail, "hg")) << tail;
    EXPECT_TRUE(hasFlag(tail, "nh")) << tail;  // not even where THP is "always"
    EXPECT_TRUE(hasFlag(whole_head, "hg")) << whole_head;
    EXPECT_TRUE(hasFlag(whole_tail, "hg")) << whole_tail;
  }
  large::release(small_tail.data);
  large::release(large_tail.data);
}

TEST(LargeBuffers, TheEnvironmentForcesTheFallback) {
  PageModeGuard guard;
  ASSERT_EQ(setenv("TESSERA_HUGE_PAGES", "0", 1), 0);
  large::resetPageMode();
  EXPECT_EQ(large::pageMode(), large::PageMode::Plain);
  ASSERT_EQ(setenv("TESSERA_HUGE_PAGES", "off", 1), 0);
  large::resetPageMode();
  EXPECT_EQ(large::pageMode(), large::PageMode::Plain);
  ASSERT_EQ(unsetenv("TESSERA_HUGE_PAGES"), 0);
}

TEST(LargeBuffers, CountersAddWhatIsHandedOut) {
  const large::Counters before = large::counters();
  const large::Block a = large::allocate(3 * kMiB, true), b = large::allocate(70 * kKiB, false);
  const large::Block small = large::allocate(1000, false);  // the heap: not counted
  // A thread's scratch is not a frame's allocation: not counted either.
  const large::Block scratch = large::allocate(70 * kKiB, true, large::Accounting::Scratch);
  const large::Block own = large::allocate(3 * kMiB, true, large::Accounting::Scratch);
  const large::Counters after = large::counters();
  EXPECT_EQ(after.blocks - before.blocks, 2u);
  EXPECT_EQ(after.bytes - before.bytes, a.bytes + b.bytes);
  EXPECT_LE(after.fresh_bytes - before.fresh_bytes, a.bytes + b.bytes);
  EXPECT_GE(scratch.bytes, 70 * kKiB);
  EXPECT_GE(own.bytes, 3 * kMiB);
  for (const large::Block& x : {a, b, small, scratch, own}) large::release(x.data);
  // A LargeArray made for scratch grows without counting.
  const large::Counters before_array = large::counters();
  LargeArray<float> array(large::Accounting::Scratch);
  array.resize(100000);
  EXPECT_EQ(large::counters().bytes, before_array.bytes);
}

// allocateOrNull, for C libraries' hooks: null instead of throwing, and a
// LargeArray adopts what it returned without a copy, freeing it when done.
TEST(LargeBuffers, AllocateOrNullAndAdoptHandOverBlocks) {
  EXPECT_EQ(large::allocateOrNull(size_t(1) << 62), nullptr);  // no such mapping
  const uint64_t mapped = large::mappedBytes();
  {
    auto* p = static_cast<float*>(large::allocateOrNull(3 * kMiB));
    ASSERT_NE(p, nullptr);
    for (size_t i = 0; i < 1000; ++i) p[i] = float(i);
    LargeArray<float> adopted;
    adopted.adopt(p, 1000);
    EXPECT_EQ(adopted.data(), p);
    EXPECT_EQ(adopted.size(), 1000u);
    EXPECT_EQ(adopted[999], 999.0f);
    EXPECT_GE(large::mappedBytes(), mapped + 3 * kMiB);
  }
  EXPECT_EQ(large::mappedBytes(), mapped) << "the adopted block was not freed";
}

// Runs under TSan (.ci/sanitizers): a first touch split over an arena's
// threads while other threads allocate and free.
TEST(LargeBuffers, ParallelFirstTouchKeepsContentsAndIsThreadSafe) {
  tbb::task_arena arena(2);
  arena.execute([&] {
    tbb::parallel_for(0, 8, [&](int i) {
      const size_t bytes = (i % 2 ? 9 : 3) * kMiB + size_t(i) * 4096;
      const large::Block b = large::allocate(bytes, true);  // touched in parallel inside
      EXPECT_TRUE(b.zeroed);
      unsigned char* p = static_cast<unsigned char*>(b.data);
      for (size_t k = 0; k < bytes; k += 4096) p[k] = uint8_t(i + 1);
      large::firstTouch(p, bytes, false);  // not zeroed: must keep every byte
      bool kept = true;
      for (size_t k = 0; k < bytes; k += 4096) kept = kept && p[k] == uint8_t(i + 1);
      EXPECT_TRUE(kept);
      large::release(large::allocate(100 * kKiB, true).data);
      large::release(b.data);
    });
  });
}

// A random sequence of operations on a LargeArray and on a std::vector
// gives the same contents (value-initialised growth included, whether the
// memory underneath was zero or reused).
TEST(LargeArray, BehavesLikeStdVector) {
  std::mt19937 rng(13);
  LargeArray<uint32_t> a;
  std::vector<uint32_t> v;
  for (int step = 0; step < 400; ++step) {
    const int op = int(rng() % 6);
    const size_t n = rng() % 3 ? rng() % 5000 : rng() % 200000;  // some past 64 KiB (the heap below 4 KiB, classes above)
    const uint32_t x = rng() % 3 ? uint32_t(rng()) : 0u;
    switch (op) {
      case 0: a.resize(n); v.resize(n); break;
      case 1: a.assign(n, x); v.assign(n, x); break;
      case 2: a.push_back(x); v.push_back(x); break;
      case 3: a.clear(); v.clear(); break;
      case 4: a.reserve(n); v.reserve(n); break;
      case 5:  // write everything (so reused memory is dirty)
        for (size_t i = 0; i < v.size(); ++i) a[i] = v[i] = uint32_t(rng());
        break;
    }
    ASSERT_EQ(a.size(), v.size()) << "step " << step;
    ASSERT_GE(a.capacity(), a.size());
    ASSERT_TRUE(std::equal(v.begin(), v.end(), a.begin())) << "step " << step << " op " << op;
  }
  LargeArray<uint32_t> copy = a;
  EXPECT_TRUE(copy == a);
  LargeArray<uint32_t> moved = std::move(copy);
  EXPECT_TRUE(moved == a);
}

TEST(LargeArray, ResizeForOverwriteKeepsTheContentsAndTheCapacity) {
  LargeArray<uint64_t> a;
  a.resizeForOverwrite(100000);
  for (size_t i = 0; i < a.size(); ++i) a[i] = i * 3;
  uint64_t* const data = a.data();
  a.resizeForOverwrite(50000);
  a.resizeForOverwrite(100000);  // within the capacity: no new memory
  EXPECT_EQ(a.data(), data);
  bool same = true;
  for (size_t i = 0; i < a.size(); ++i) same = same && a[i] == i * 3;
  EXPECT_TRUE(same);
}

TEST(Plane, FreshZerosAreZeroAndRefillsRefill) {
  Plane<float> p;
  p.assign(1 << 20, 0.0f);  // fresh memory: touched, not written
  EXPECT_TRUE(allZero(p.data(), p.size() * sizeof(float)));
  std::fill(p.begin(), p.end(), 7.0f);
  p.assign(1 << 20, 0.0f);  // the same memory, dirty: filled
  EXPECT_TRUE(allZero(p.data(), p.size() * sizeof(float)));
  p.assign(300000, -1.0f);
  bool all = true;
  for (float f : p) all = all && f == -1.0f;
  EXPECT_TRUE(all);
}

// The default scene with 600 point lights (several light chunks) and every
// variant: every kind of large buffer is in use.
Scene busyRoom() {
  Expected<LoadedScene> loaded = loadGltf(kRoom);
  EXPECT_TRUE(loaded.ok()) << loaded.error().message;
  if (!loaded.ok()) return {};
  Scene scene = std::move(loaded->scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (int i = 0; i < 600; ++i) {
    Light l;
    l.type = LightType::Point;
    l.position = Vec3(u(rng), 0.5f * u(rng) + 1.5f, u(rng));
    l.diffuse = l.specular = Vec3(0.05f);
    l.attenuation = Vec3(1.0f, 0.0f, 1.0f);
    l.range = 1.5f;
    scene.lights.push_back(l);
  }
  return scene;
}

RenderSettings busySettings(int w, int h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.threads = 2;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Gouraud, ShadingVariant::Flat,
                ShadingVariant::Toon};
  s.light_count = true;
  return s;
}

TEST(LargeBuffers, RendersAreBitIdenticalWithAndWithoutHugePages) {
  PageModeGuard guard;
  const Scene scene = busyRoom();
  const RenderSettings settings = busySettings(1100, 700);  // planes past 2 MiB and under
  large::setPageMode(large::PageMode::Huge);
  Expected<Frame> huge = render(scene, settings);
  ASSERT_TRUE(huge.ok()) << huge.error().message;
  large::setPageMode(large::PageMode::Plain);
  Expected<Frame> plain = render(scene, settings);
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  expectSameFrame(*plain, *huge, "plain pages vs huge pages");
  EXPECT_GT(huge->stats.alloc_bytes, 0u);
  EXPECT_GT(plain->stats.alloc_bytes, 0u);
}

TEST(LargeBuffers, AReusedRendererEqualsAFreshOneAndAllocatesNothingWhenSteady) {
  const Scene scene = busyRoom();
  Renderer renderer(2);
  Frame frame;
  // Something else first, larger and with another variant set, so the
  // buffers reused below hold stale values.
  RenderSettings other = busySettings(900, 800);
  other.variants = {ShadingVariant::Toon, ShadingVariant::Gouraud};
  ASSERT_TRUE(renderer.render(scene, other, frame).ok());
  const RenderSettings settings = busySettings(640, 360);
  ASSERT_TRUE(renderer.render(scene, settings, frame).ok());
  ASSERT_TRUE(renderer.render(scene, settings, frame).ok());
  EXPECT_EQ(frame.stats.alloc_bytes, 0u) << "a steady frame allocated";
  // A wide frame too: per-row scratch of a 2048-pixel row is past the
  // heap's 4 KiB (core/huge_pages.h), so a per-frame temporary would show.
  RenderSettings wide = busySettings(2048, 64);
  wide.variants = {ShadingVariant::Phong, ShadingVariant::Toon, ShadingVariant::Gouraud,
                   ShadingVariant::Flat};
  wide.light_count = true;
  ASSERT_TRUE(renderer.render(scene, wide, frame).ok());
  ASSERT_TRUE(renderer.render(scene, wide, frame).ok());
  EXPECT_EQ(frame.stats.alloc_bytes, 0u) << "a steady wide frame allocated";
  ASSERT_TRUE(renderer.render(scene, settings, frame).ok());
  Expected<Frame> fresh = render(scene, settings);
  ASSERT_TRUE(fresh.ok()) << fresh.error().message;
  expectSameFrame(frame, *fresh, "reused renderer vs fresh");
  // A first frame allocates at least its G-buffer and its four images.
  const uint64_t pixels = 640 * 360;
  EXPECT_GE(fresh->stats.alloc_bytes, pixels * (GBuffer::kBytesPerPixel + 12 + 4 * 16));
}

}  // namespace
}  // namespace tessera
