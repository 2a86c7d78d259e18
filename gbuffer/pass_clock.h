// Busy-time accounting of the G-buffer pass, to measure how much of it runs
// on one thread. Every piece of work (a serial section on the calling
// thread, or one parallel task) adds its duration to busy_ns. With T threads
// and a wall time W during which at least one thread works, the time with
// exactly one thread busy is at most (T W - busy) / (T - 1): each moment with
// k >= 2 busy threads adds k to busy but at most T, so this bound counts
// scheduling gaps and tail imbalance as single-threaded too (conservative).
// cpu_ns sums the same scopes' thread CPU time when `thread_cpu` is set: the
// work itself, which, unlike wall time, does not grow when other processes
// share the cores. It is off by default: CLOCK_THREAD_CPUTIME_ID is a system
// call (1.4-1.7 us on this VM, where steady_clock is 30 ns from the vDSO),
// and a 1080p pass opens ~1,500 scopes: measured, 15% of the field's pass.
#pragma once

#include <time.h>

#include <atomic>
#include <chrono>
#include <cstdint>

namespace tessera::raster {

struct PassClock {
  explicit PassClock(bool with_thread_cpu = false) : thread_cpu(with_thread_cpu) {}
  const bool thread_cpu;
  std::atomic<int64_t> busy_ns{0};
  std::atomic<int64_t> cpu_ns{0};
};

inline int64_t threadCpuNs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// Adds the scope's duration to clock (when not null).
class BusyScope {
 public:
  explicit BusyScope(PassClock* clock)
      : clock_(clock),
        t0_(clock ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{}),
        cpu0_(clock && clock->thread_cpu ? threadCpuNs() : 0) {}
  ~BusyScope() {
    if (!clock_) return;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now() - t0_).count();
    clock_->busy_ns.fetch_add(int64_t(ns), std::memory_order_relaxed);
    if (clock_->thread_cpu)
      clock_->cpu_ns.fetch_add(threadCpuNs() - cpu0_, std::memory_order_relaxed);
  }
  BusyScope(const BusyScope&) = delete;
  BusyScope& operator=(const BusyScope&) = delete;

 private:
  PassClock* clock_;
  std::chrono::steady_clock::time_point t0_;
  int64_t cpu0_;
};

}  // namespace tessera::raster
