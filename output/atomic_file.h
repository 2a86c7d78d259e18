// Writing an output file all-or-nothing.
//
// AtomicFile creates a uniquely named temporary file next to the target
// (same folder, so rename(2) cannot cross file systems), hands it to a
// writer as a path or a FILE*, and on commit() flushes, fsyncs and renames
// it over the target. If commit() is never reached or fails, the temporary
// file is removed and an existing target is left as it was. Every failure
// is an ErrorKind::Output error "<target>: <problem>".
//
// Every live temporary file is also listed in a fixed, lock-free registry,
// so that a signal handler can remove them all (removeTemporaryOutputFiles
// in <tessera/image_output.h>) before it exits without running destructors.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string_view>

#include <tessera/error.h>

namespace tessera {

class PendingFiles;

class AtomicFile {
 public:
  // Creates ".<name>.tmp-XXXXXX" in the target's folder, open for binary
  // writing. Fails if the folder is missing or unwritable, or if the target
  // exists and is not a regular file. A target that is a symbolic link is
  // resolved, so the file it points to is replaced rather than the link.
  static Expected<AtomicFile> create(const std::filesystem::path& target);

  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary file unless committed

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& tempPath() const { return temp_; }  // empty once done

  // The open temporary file; the caller writes and seeks but never closes
  // it. Null once commit() was called.
  std::FILE* stream() { return stream_; }

  // Flushes, fsyncs, closes and renames into place: finish() then
  // publish(). Call at most once; after a failure the temporary file is
  // already gone.
  Status commit();
  // The two halves of commit(), for files put in place together
  // (PendingFiles): finish() flushes, fsyncs and closes the temporary file;
  // publish() renames a finished file into place (and syncs its folder).
  Status finish();
  Status publish();
  // Whether finish() was called (and succeeded: a failed one removed the file).
  bool finished() const { return stream_ == nullptr; }
  // Hands every byte written so far to the kernel and starts writing the
  // whole file to disk, for a file that finish() syncs later
  // (PendingFiles::When::SyncOnPublish). A failed write (a full disk)
  // closes and removes the temporary file and names it.
  Status flush();

  // Hands the bytes written so far to the kernel and starts writing the
  // range [from, to) of the file to disk, so that the fsync in finish()
  // waits for less (a large file is written while it is still being made).
  // Best effort: errors surface in finish().
  void startWriteback(uint64_t from, uint64_t to);

  // An Output error "<target>: <problem>", for a writer's own failures.
  Error error(std::string_view problem) const;

 private:
  AtomicFile(std::filesystem::path target, std::filesystem::path destination,
             std::filesystem::path temp, std::FILE* stream, int slot);
  void discard();  // closes and removes the temporary file
  Status handOver();  // flush()'s and finish()'s first step: the bytes to the kernel

  std::filesystem::path target_;       // as the caller named it, for messages
  std::filesystem::path destination_;  // target_ with a final symlink resolved
  std::filesystem::path temp_;
  std::FILE* stream_ = nullptr;
  int slot_ = -1;  // in the registry removeTemporaryOutputFiles() walks; -1: none
};

// The end of every writer: commit() the file, or, with `pending`, finish()
// it (flush() it where the pending files sync on publish) and leave it
// there to be published with the frame's other files.
Status commitOrDefer(AtomicFile&& file, PendingFiles* pending);

}  // namespace tessera
