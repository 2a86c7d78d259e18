#include "output/atomic_file.h"

#include <tessera/output.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <string>
#include <system_error>
#include <utility>

#include "core/check.h"

namespace tessera {
namespace fs = std::filesystem;

namespace {

std::string describeErrno(std::string_view what, int err) {
  return std::string(what) + ": " + std::strerror(err);
}

std::string randomSuffix(std::random_device& entropy) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::uniform_int_distribution<int> pick(0, sizeof(kAlphabet) - 2);
  std::string suffix(6, ' ');
  for (char& c : suffix) c = kAlphabet[pick(entropy)];
  return suffix;
}

}  // namespace

Expected<AtomicFile> AtomicFile::create(const fs::path& target) {
  auto fail = [&](std::string problem) {
    return makeError(ErrorKind::Output, target.string() + ": " + problem);
  };
  if (!target.has_filename()) return fail("not a file name");

  // Replace what a symlink points to, not the link itself.
  std::error_code ec;
  fs::path destination = target;
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    fs::path resolved = fs::weakly_canonical(target, ec);
    if (!ec) destination = resolved;
  }
  // Renaming over a device or folder would be wrong (as root, /dev is writable).
  const fs::file_status status = fs::status(destination, ec);
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    return fail("exists and is not a regular file");
  }

  const fs::path folder = destination.parent_path();
  const std::string name = destination.filename().string();
  std::random_device entropy;
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path temp = folder / ("." + name + ".tmp-" + randomSuffix(entropy));
    // Like mkstemp, but mode 0666 lets the umask decide the final permissions
    // (mkstemp's 0600 would survive the rename).
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST) continue;
      const std::string shown = folder.empty() ? "." : folder.string();
      return fail(describeErrno("cannot create a file in \"" + shown + "\"", errno));
    }
    std::FILE* stream = ::fdopen(fd, "wb");
    if (stream == nullptr) {
      const int err = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      return fail(describeErrno("cannot open a stream", err));
    }
    return AtomicFile(target, std::move(destination), std::move(temp), stream);
  }
  return fail("cannot find an unused temporary file name");
}

AtomicFile::AtomicFile(fs::path target, fs::path destination, fs::path temp, std::FILE* stream)
    : target_(std::move(target)),
      destination_(std::move(destination)),
      temp_(std::move(temp)),
      stream_(stream) {}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      destination_(std::move(other.destination_)),
      temp_(std::exchange(other.temp_, {})),
      stream_(std::exchange(other.stream_, nullptr)) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    discard();
    target_ = std::move(other.target_);
    destination_ = std::move(other.destination_);
    temp_ = std::exchange(other.temp_, {});
    stream_ = std::exchange(other.stream_, nullptr);
  }
  return *this;
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
  if (stream_ != nullptr) std::fclose(std::exchange(stream_, nullptr));
  if (!temp_.empty()) ::unlink(std::exchange(temp_, {}).c_str());
}

Error AtomicFile::error(std::string_view problem) const {
  return makeError(ErrorKind::Output, target_.string() + ": " + std::string(problem));
}

Status AtomicFile::commit() {
  TESSERA_CHECK(stream_ != nullptr);
  std::FILE* stream = std::exchange(stream_, nullptr);
  auto fail = [&](std::string problem) {
    ::unlink(std::exchange(temp_, {}).c_str());
    return error(problem);
  };

  // A write error may only surface here: data still buffered, or ENOSPC
  // and EIO that the file system reports late, on fsync or close.
  if (std::fflush(stream) != 0) {
    const int err = errno;
    std::fclose(stream);
    return fail(describeErrno("cannot write", err));
  }
  if (std::ferror(stream)) {
    std::fclose(stream);
    return fail("cannot write the file");
  }
  if (::fsync(::fileno(stream)) != 0) {
    const int err = errno;
    std::fclose(stream);
    return fail(describeErrno("cannot write to disk", err));
  }
  if (std::fclose(stream) != 0) return fail(describeErrno("cannot close", errno));
  if (std::rename(temp_.c_str(), destination_.c_str()) != 0) {
    return fail(describeErrno("cannot rename the finished file into place", errno));
  }
  temp_.clear();

  // Best effort: the file is already in place, and a failed folder sync only
  // risks losing the rename in a crash.
  const fs::path folder = destination_.parent_path();
  const int dir =
      ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return {};
}

Status checkOutputPath(const std::filesystem::path& path) {
  Expected<AtomicFile> probe = AtomicFile::create(path);  // its destructor removes it
  if (!probe) return probe.error();
  return {};
}

}  // namespace tessera
