// Which files a scene may read: its own folder and below, plus folders the
// caller allows (`--allow-path DIR`). A glTF buffer or image URI is refused
// when it is absolute, has a scheme (file://, http://, ...), or resolves --
// after `..` and every symbolic link -- outside those folders. Data URIs are
// not files and never come here.
//
// Every external read of a scene goes through PathPolicy::read, which also
// caps the size of one file and the bytes read by the whole load.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <tessera/error.h>

namespace tessera {

class PathPolicy {
 public:
  // `scene_folder` is the folder of the scene file (its URIs are relative to
  // it); `allowed` are further folders URIs may resolve into. Folders that do
  // not exist allow nothing.
  PathPolicy(const std::filesystem::path& scene_folder,
             const std::vector<std::filesystem::path>& allowed);

  // The canonical file a URI (already percent-decoded) names, or an error
  // saying why it is refused: ErrorKind::Scene "<uri>: <problem>".
  Expected<std::filesystem::path> resolve(const std::string& uri) const;

  // True when `path` (canonical) lies in one of the allowed folders.
  bool allows(const std::filesystem::path& canonical_path) const;

  const std::filesystem::path& sceneFolder() const { return scene_folder_; }

 private:
  std::filesystem::path scene_folder_;          // canonical; empty if it does not exist
  std::vector<std::filesystem::path> roots_;    // canonical, scene folder first
};

// Reads a whole regular file of at most `max_bytes` bytes. Errors:
// ErrorKind::Scene (missing, not a regular file, unreadable) or
// ErrorKind::Resource (larger than max_bytes), "<path>: <problem>".
Expected<std::vector<unsigned char>> readFileLimited(const std::filesystem::path& path,
                                                     uint64_t max_bytes);

// readFileLimited's checks and errors, reading into the memory that
// `allocate(size)` returns (called once, after the checks; it may return
// null only for size 0, and may throw std::bad_alloc). Returns the size.
Expected<size_t> readFileInto(const std::filesystem::path& path, uint64_t max_bytes,
                              const std::function<unsigned char*(size_t)>& allocate);

}  // namespace tessera
