#include "output/atomic_file.h"

#include <tessera/image_output.h>
#include <tessera/output.h>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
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

// The live temporary files, for removeTemporaryOutputFiles(): a slot is
// free (0), being filled (1), live (2) or removed by a signal handler (3).
// Enough for every file of the two frames a sequence has in flight at once
// (one being written, one being put in place); a file that finds no slot
// is still removed by its destructor, only not by a signal handler.
constexpr int kSlots = 64;
struct TempSlot {
  std::atomic<int> state{0};
  char path[4096] = {};
};
// constinit: zero-initialized in .bss, with no start-up code. A dynamic
// initializer wrote each slot's state at start, 64 slots on 64 pages: 64
// page faults (~1 ms on this VM) in every process, writing files or not.
constinit TempSlot g_temp_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free);

int registerTemp(const fs::path& temp) {
  const std::string& p = temp.native();
  if (p.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_temp_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_temp_slots[i].path, p.c_str(), p.size() + 1);
      g_temp_slots[i].state.store(2, std::memory_order_release);
      return i;
    }
  }
  return -1;
}

void unregisterTemp(int& slot) {
  if (slot >= 0) g_temp_slots[slot].state.store(0, std::memory_order_release);
  slot = -1;
}

}  // namespace

void removeTemporaryOutputFiles() noexcept {
  for (TempSlot& slot : g_temp_slots) {
    int expected = 2;
    if (slot.state.compare_exchange_strong(expected, 3)) ::unlink(slot.path);
  }
}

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
    // Listed before it exists, so that no signal finds it unlisted.
    int slot = registerTemp(temp);
    // Like mkstemp, but mode 0666 lets the umask decide the final permissions
    // (mkstemp's 0600 would survive the rename).
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      const int err = errno;
      unregisterTemp(slot);
      errno = err;
      if (errno == EEXIST) continue;
      const std::string shown = folder.empty() ? "." : folder.string();
      return fail(describeErrno("cannot create a file in \"" + shown + "\"", errno));
    }
    std::FILE* stream = ::fdopen(fd, "wb");
    if (stream == nullptr) {
      const int err = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      unregisterTemp(slot);
      return fail(describeErrno("cannot open a stream", err));
    }
    return AtomicFile(target, std::move(destination), std::move(temp), stream, slot);
  }
  return fail("cannot find an unused temporary file name");
}

AtomicFile::AtomicFile(fs::path target, fs::path destination, fs::path temp, std::FILE* stream,
                       int slot)
    : target_(std::move(target)),
      destination_(std::move(destination)),
      temp_(std::move(temp)),
      stream_(stream),
      slot_(slot) {}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      destination_(std::move(other.destination_)),
      temp_(std::exchange(other.temp_, {})),
      stream_(std::exchange(other.stream_, nullptr)),
      slot_(std::exchange(other.slot_, -1)) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    discard();
    target_ = std::move(other.target_);
    destination_ = std::move(other.destination_);
    temp_ = std::exchange(other.temp_, {});
    stream_ = std::exchange(other.stream_, nullptr);
    slot_ = std::exchange(other.slot_, -1);
  }
  return *this;
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
  if (stream_ != nullptr) std::fclose(std::exchange(stream_, nullptr));
  if (!temp_.empty()) ::unlink(std::exchange(temp_, {}).c_str());
  unregisterTemp(slot_);
}

Error AtomicFile::error(std::string_view problem) const {
  return makeError(ErrorKind::Output, target_.string() + ": " + std::string(problem));
}

// A write error may only surface here: data still buffered, or ENOSPC and
// EIO that the file system reports late. On failure the temporary file is
// closed and removed.
Status AtomicFile::handOver() {
  TESSERA_CHECK(stream_ != nullptr);
  if (std::fflush(stream_) != 0) {
    const int err = errno;
    discard();
    return error(describeErrno("cannot write", err));
  }
  if (std::ferror(stream_)) {
    discard();
    return error("cannot write the file");
  }
  return {};
}

Status AtomicFile::finish() {
  if (Status s = handOver(); !s) return s;
  std::FILE* stream = std::exchange(stream_, nullptr);
  auto fail = [&](std::string problem) {
    ::unlink(std::exchange(temp_, {}).c_str());
    unregisterTemp(slot_);
    return error(problem);
  };
  // ENOSPC and EIO can also come on fsync or close.
  if (::fsync(::fileno(stream)) != 0) {
    const int err = errno;
    std::fclose(stream);
    return fail(describeErrno("cannot write to disk", err));
  }
  if (std::fclose(stream) != 0) return fail(describeErrno("cannot close", errno));
  return {};
}

Status AtomicFile::publish() {
  TESSERA_CHECK(stream_ == nullptr && !temp_.empty());
  if (std::rename(temp_.c_str(), destination_.c_str()) != 0) {
    const int err = errno;
    ::unlink(std::exchange(temp_, {}).c_str());
    unregisterTemp(slot_);
    return error(describeErrno("cannot rename the finished file into place", err));
  }
  temp_.clear();
  unregisterTemp(slot_);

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

Status AtomicFile::flush() {
  if (Status s = handOver(); !s) return s;
  // Best effort, as startWriteback: the sync in finish() reports errors.
  ::sync_file_range(::fileno(stream_), 0, 0, SYNC_FILE_RANGE_WRITE);
  return {};
}

Status AtomicFile::commit() {
  if (Status s = finish(); !s) return s;
  return publish();
}

void AtomicFile::startWriteback(uint64_t from, uint64_t to) {
  if (stream_ == nullptr || to <= from) return;
  // Best effort (fsync reports errors): the buffered bytes go to the
  // kernel, and the kernel starts writing the range to disk now.
  if (std::fflush(stream_) != 0) return;
  ::sync_file_range(::fileno(stream_), off_t(from), off_t(to - from), SYNC_FILE_RANGE_WRITE);
}

Status commitOrDefer(AtomicFile&& file, PendingFiles* pending) {
  if (pending == nullptr) return file.commit();
  const bool sync_now = pending->sync() == PendingFiles::When::SyncInWriter;
  if (Status s = sync_now ? file.finish() : file.flush(); !s) return s;
  pending->add(std::move(file));
  return {};
}

Status checkOutputPath(const std::filesystem::path& path) {
  Expected<AtomicFile> probe = AtomicFile::create(path);  // its destructor removes it
  if (!probe) return probe.error();
  return {};
}

}  // namespace tessera
