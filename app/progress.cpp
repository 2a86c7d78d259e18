#include "app/progress.h"

#include <unistd.h>

namespace tessera {

Progress::Progress(bool enabled, std::FILE* stream)
    : enabled_(enabled), terminal_(enabled && isatty(fileno(stream))), stream_(stream) {}

Progress::~Progress() {
  if (enabled_ && terminal_ && !stage_.empty()) std::fputc('\n', stream_);
}

void Progress::begin(std::string_view stage, size_t total) {
  if (!enabled_) return;
  {
    std::lock_guard lock(print_mutex_);
    stage_ = stage;
    total_ = total;
  }
  done_ = 0;
  last_percent_ = -1;
  print(0, false);
}

void Progress::advance(size_t units) {
  if (!enabled_) return;
  const size_t done = done_.fetch_add(units) + units;
  const int percent = total_ ? int(100 * std::min(done, total_) / total_) : 100;
  // Terminals update every percent; logs every 25%.
  const int step = terminal_ ? 1 : 25;
  int last = last_percent_.load();
  if (percent / step <= last / step || percent == 100) return;
  if (last_percent_.compare_exchange_strong(last, percent)) print(percent, false);
}

void Progress::end() {
  if (!enabled_) return;
  print(100, true);
}

void Progress::print(int percent, bool final) {
  std::lock_guard lock(print_mutex_);
  if (terminal_) {
    std::fprintf(stream_, "\r%-10s %3d%%%s", stage_.c_str(), percent, final ? "" : "");
    if (final) std::fputc('\n', stream_);
    std::fflush(stream_);
  } else {
    std::fprintf(stream_, "%s %d%%\n", stage_.c_str(), percent);
  }
  if (final) stage_.clear();
}

}  // namespace tessera
