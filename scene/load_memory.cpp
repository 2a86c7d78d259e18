// Huge-page advice and file reading for the loader (scene/load_memory.h).
#include "scene/load_memory.h"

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
  namespace fs = std::filesystem;
  auto fail = [&](ErrorKind kind, const std::string& problem) {
    return makeError(kind, path.string() + ": " + problem);
  };
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return fail(ErrorKind::Scene, "no such file");
  if (!fs::is_regular_file(st)) return fail(ErrorKind::Scene, "not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return fail(ErrorKind::Scene, "cannot read its size: " + ec.message());
  if (size > max_bytes)
    return fail(ErrorKind::Resource, "is " + std::to_string(size) + " bytes, over the limit of " +
                                         std::to_string(max_bytes) + " bytes");
  if (size > SIZE_MAX - kHugePage) return fail(ErrorKind::Resource, "too large to hold");

  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return fail(ErrorKind::Scene, "cannot open the file");
  FileBytes bytes;
  bytes.size = static_cast<size_t>(size);
  if (bytes.size > 0) {
    const size_t rounded = (bytes.size + kHugePage - 1) / kHugePage * kHugePage;
    bytes.data.reset(static_cast<unsigned char*>(bytes.size >= kHugePage
                                                     ? std::aligned_alloc(kHugePage, rounded)
                                                     : std::malloc(bytes.size)));
    if (!bytes.data) {
      std::fclose(f);
      throw std::bad_alloc();
    }
    if (bytes.size >= kHugePage) adviseHugePages(bytes.data.get(), rounded);
  }
  const size_t got = bytes.size == 0 ? 0 : std::fread(bytes.data.get(), 1, bytes.size, f);
  // One more byte tells whether the file grew since it was measured.
  const bool grew = std::fgetc(f) != EOF;
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed || got != bytes.size) return fail(ErrorKind::Scene, "read error");
  if (grew) return fail(ErrorKind::Scene, "changed size while it was read");
  return bytes;
}

}  // namespace tessera::gltf
