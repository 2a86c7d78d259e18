// Huge-page advice and file reading for the loader (scene/load_memory.h).
#include "scene/load_memory.h"

#include "scene/path_policy.h"

#include <sys/mman.h>

#include <cstdio>
#include <string>
#include <system_error>

namespace tessera::gltf {

void adviseHugePages(const void* data, size_t bytes) {
  const uintptr_t begin = reinterpret_cast<uintptr_t>(data);
  const uintptr_t first = (begin + kHugePage - 1) / kHugePage * kHugePage;
  const uintptr_t last = (begin + bytes) / kHugePage * kHugePage;
  if (last <= first) return;
  madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

Expected<FileBytes> readFileToHugePages(const std::filesystem::path& path, uint64_t max_bytes) {
  FileBytes bytes;
  Expected<size_t> read = readFileInto(path, max_bytes, [&](size_t n) -> unsigned char* {
    if (n == 0) return nullptr;
    const size_t rounded = (n + kHugePage - 1) / kHugePage * kHugePage;
    bytes.data.reset(static_cast<unsigned char*>(
        n >= kHugePage ? std::aligned_alloc(kHugePage, rounded) : std::malloc(n)));
    if (!bytes.data) throw std::bad_alloc();
    if (n >= kHugePage) adviseHugePages(bytes.data.get(), rounded);
    return bytes.data.get();
  });
  if (!read) return read.error();
  bytes.size = *read;
  return bytes;
}

}  // namespace tessera::gltf
