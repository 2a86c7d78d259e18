// A happens-before edge, visible to ThreadSanitizer, between the code
// around a oneTBB parallel loop and the loop's tasks.
//
// Debian's oneTBB is not built with TSan, so the scheduler's own hand-off
// of a task to a worker, and its join, are invisible to it; .ci/tsan.supp
// drops the reports whose stacks pass through libtbb. Where a loop passes a
// lot of data between threads (light culling scatters ~10^5 list entries),
// every 8-byte cell of it was reported and suppressed one at a time, and
// the TSan run of one test took 45 s to over 10 minutes (2 s with these
// edges). A release before the loop and an acquire at the start of each
// task (and the reverse at a task's end) state the order the scheduler
// already provides; in a normal build they are a few uncontended atomic
// operations per task.
#pragma once

#include <atomic>
#include <cstdint>

namespace tessera {

// One loop's edges, calling thread -> tasks and tasks -> calling thread,
// on two atomics so that no edge appears between two tasks (TSan still sees
// tasks that run at the same time as unordered, whichever ends first).
class TaskHandoff {
 public:
  // On the calling thread, before the loop: its writes so far happen before
  // every task that calls taskBegins().
  void beforeTasks() { to_tasks_.fetch_add(1, std::memory_order_release); }
  void taskBegins() const { (void)to_tasks_.load(std::memory_order_acquire); }
  // At a task's end: its writes happen before afterTasks() returns.
  void taskEnds() { to_caller_.fetch_add(1, std::memory_order_release); }
  void afterTasks() const { (void)to_caller_.load(std::memory_order_acquire); }

 private:
  std::atomic<uint32_t> to_tasks_{0}, to_caller_{0};
};

}  // namespace tessera
