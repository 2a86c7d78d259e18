// The memory this process may use, and the budget derived from it: the
// scene loader and the frame driver refuse work that would not fit, with a
// clear error instead of the OOM killer.
#pragma once

#include <cstdint>
#include <limits>

namespace tessera {

// Physical memory, or the cgroup v2/v1 limit or the address-space limit
// (RLIMIT_AS, ulimit -v) of this process when lower; 0 when none can be read.
uint64_t availableMemoryBytes();

// Half of availableMemoryBytes(); 4 GiB when that is unknown.
uint64_t defaultMemoryBudget();

// `requested` bytes, or defaultMemoryBudget() for 0.
uint64_t resolveMemoryBudget(uint64_t requested);

// Sizes add and multiply without wrapping: a hostile count saturates.
inline uint64_t saturatingMul(uint64_t a, uint64_t b) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a)
    return std::numeric_limits<uint64_t>::max();
  return a * b;
}

inline uint64_t saturatingAdd(uint64_t a, uint64_t b) {
  return b > std::numeric_limits<uint64_t>::max() - a ? std::numeric_limits<uint64_t>::max()
                                                      : a + b;
}

}  // namespace tessera
