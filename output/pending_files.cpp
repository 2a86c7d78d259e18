// PendingFiles: a frame's finished files, renamed into place together.

#include <mutex>
#include <vector>

#include "output/atomic_file.h"
#include <tessera/image_output.h>

namespace tessera {

struct PendingFiles::Files {
  std::mutex mutex;  // writers on several threads add at once
  std::vector<AtomicFile> files;
};

PendingFiles::PendingFiles(When sync) : files_(std::make_unique<Files>()), sync_(sync) {}
PendingFiles::~PendingFiles() = default;  // each unpublished AtomicFile removes its file

void PendingFiles::add(AtomicFile&& file) {
  std::lock_guard<std::mutex> lock(files_->mutex);
  files_->files.push_back(std::move(file));
}

size_t PendingFiles::size() const {
  std::lock_guard<std::mutex> lock(files_->mutex);
  return files_->files.size();
}

Status PendingFiles::publish() {
  std::vector<AtomicFile> files;
  {
    std::lock_guard<std::mutex> lock(files_->mutex);
    files.swap(files_->files);
  }
  // Every file synced before any is renamed: a frame replaces all of its
  // files or none.
  for (AtomicFile& file : files) {
    if (!file.finished()) {
      if (Status s = file.finish(); !s) return s;  // all are removed with `files`
    }
  }
  for (AtomicFile& file : files) {
    if (Status s = file.publish(); !s) return s;  // the rest are removed with `files`
  }
  return {};
}

}  // namespace tessera
