// The CLI's progress listener: progress on stderr for long work: the stage and its percent, one updating
// line on a terminal, plain lines otherwise (a log file gets one line per
// stage and per 25%). Thread-safe: workers report as they finish pieces.
#pragma once

#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>

#include <tessera/progress.h>

namespace tessera {

class Progress final : public ProgressListener {
 public:
  // A disabled Progress (quiet) prints nothing.
  explicit Progress(bool enabled, std::FILE* stream = stderr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Starts a stage of `total` units of work.
  void begin(std::string_view stage, size_t total) override;
  // Reports `units` more units done (any thread).
  void advance(size_t units = 1) override;
  // Ends the current stage at 100%.
  void end() override;

 private:
  void print(int percent, bool final);

  bool enabled_;
  bool terminal_;
  std::FILE* stream_;
  std::string stage_;
  size_t total_ = 0;
  std::atomic<size_t> done_{0};
  std::atomic<int> last_percent_{-1};
  std::mutex print_mutex_;
};

}  // namespace tessera
