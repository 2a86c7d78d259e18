#include "scene/path_policy.h"

#include <cctype>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <system_error>

namespace tessera {
namespace {

namespace fs = std::filesystem;

// RFC 3986 scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":"
bool hasScheme(const std::string& uri) {
  const size_t colon = uri.find(':');
  if (colon == std::string::npos || colon == 0) return false;
  if (!std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (size_t i = 1; i < colon; ++i) {
    const unsigned char c = static_cast<unsigned char>(uri[i]);
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
  }
  return true;
}

// `inner` is `root` or below it; both canonical.
bool isWithin(const fs::path& inner, const fs::path& root) {
  auto r = root.begin();
  auto i = inner.begin();
  for (; r != root.end(); ++r, ++i) {
    if (i == inner.end() || *i != *r) {
      // A trailing empty element (root "a/b/") matches anything.
      return r->empty() && std::next(r) == root.end();
    }
  }
  return true;
}

fs::path canonicalFolder(const fs::path& folder) {
  std::error_code ec;
  fs::path c = fs::canonical(folder.empty() ? fs::path(".") : folder, ec);
  if (ec || !fs::is_directory(c, ec)) return {};
  return c;
}

}  // namespace

PathPolicy::PathPolicy(const fs::path& scene_folder, const std::vector<fs::path>& allowed)
    : scene_folder_(canonicalFolder(scene_folder)) {
  if (!scene_folder_.empty()) roots_.push_back(scene_folder_);
  for (const fs::path& a : allowed) {
    fs::path c = canonicalFolder(a);
    if (!c.empty()) roots_.push_back(std::move(c));
  }
}

bool PathPolicy::allows(const fs::path& canonical_path) const {
  for (const fs::path& root : roots_)
    if (isWithin(canonical_path, root)) return true;
  return false;
}

Expected<fs::path> PathPolicy::resolve(const std::string& uri) const {
  auto refuse = [&](const std::string& problem) {
    return makeError(ErrorKind::Scene, "uri \"" + uri + "\" " + problem);
  };
  if (uri.empty()) return refuse("is empty");
  if (uri.find('\0') != std::string::npos) return refuse("contains a NUL byte");
  if (hasScheme(uri))
    return refuse("has a scheme; only relative paths and data: URIs are accepted");
  const fs::path relative(uri);
  if (relative.is_absolute() || uri[0] == '/' || uri[0] == '\\')
    return refuse("is an absolute path; only paths relative to the scene are accepted");
  if (scene_folder_.empty()) return refuse("cannot be resolved: the scene's folder is missing");

  // weakly_canonical resolves `..` and every symbolic link of the part that
  // exists, so a link that points out of the folder is caught too.
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(scene_folder_ / relative, ec);
  if (ec) return refuse("cannot be resolved: " + ec.message());
  if (!allows(target))
    return refuse("resolves to " + target.string() +
                  ", outside the scene's folder and the allowed folders");
  return target;
}

Expected<size_t> readFileInto(const fs::path& path, uint64_t max_bytes,
                              const std::function<unsigned char*(size_t)>& allocate) {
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
  // Room for a caller that rounds the size up to its page size.
  if (size > SIZE_MAX / 2) return fail(ErrorKind::Resource, "too large to hold");

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (f == nullptr) return fail(ErrorKind::Scene, "cannot open the file");
  const size_t n = static_cast<size_t>(size);
  unsigned char* data = allocate(n);
  const size_t got = n == 0 ? 0 : std::fread(data, 1, n, f.get());
  // One more byte tells whether the file grew since it was measured.
  const bool grew = std::fgetc(f.get()) != EOF;
  const bool failed = std::ferror(f.get()) != 0;
  f.reset();
  if (failed || got != n) return fail(ErrorKind::Scene, "read error");
  if (grew) return fail(ErrorKind::Scene, "changed size while it was read");
  return n;
}

Expected<std::vector<unsigned char>> readFileLimited(const fs::path& path, uint64_t max_bytes) {
  std::vector<unsigned char> bytes;
  Expected<size_t> read = readFileInto(path, max_bytes, [&](size_t n) {
    bytes.resize(n);
    return bytes.data();
  });
  if (!read) return read.error();
  return bytes;
}

}  // namespace tessera
