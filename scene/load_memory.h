// Memory for the loader's large arrays -- the file's bytes, the node and
// light records, the Scene's nodes and lights -- in transparent huge pages
// where the kernel gives them (THP "madvise" mode, as on the machines we
// measure on).
//
// Why: a load of 262,144 lights first touches ~400 MB, and here a 4 KiB
// page fault costs several microseconds: in 4 KiB pages touching alone took
// about as long as parsing. Where huge pages cannot be had the memory is
// the same, in 4 KiB pages; nothing read depends on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <new>

#include <tessera/error.h>

namespace tessera::gltf {

inline constexpr size_t kHugePage = size_t{2} << 20;

// Marks the whole 2 MiB pages inside [data, data + bytes) for huge pages
// (madvise MADV_HUGEPAGE); for memory not yet touched. Errors are ignored:
// the pages stay 4 KiB.
void adviseHugePages(const void* data, size_t bytes);

// Large blocks (2 MiB and up) 2 MiB-aligned and advised; smaller ones from
// the ordinary heap. For the records' vectors.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_alloc();
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
    adviseHugePages(p, rounded);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHugePage)
      ::operator delete(p);
    else
      std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

// A file's bytes, not zero-filled before they are read.
struct FileBytes {
  struct Free {
    void operator()(unsigned char* p) const { std::free(p); }
  };
  std::unique_ptr<unsigned char, Free> data;
  size_t size = 0;

  void release() {
    data.reset();
    size = 0;
  }
};

// readFileLimited (scene/path_policy.h) into huge pages: the same checks and
// messages (no such file, not a regular file, over `max_bytes`, read error,
// changed size while it was read).
Expected<FileBytes> readFileToHugePages(const std::filesystem::path& path, uint64_t max_bytes);

}  // namespace tessera::gltf
