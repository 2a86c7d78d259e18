#include "core/memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <limits>
#include <string>

namespace tessera {
namespace {

// A number from a cgroup file: "max" or garbage means no limit.
uint64_t readLimit(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text.empty() || text == "max") return 0;
  uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return 0;
    if (v > (std::numeric_limits<uint64_t>::max() - 9) / 10) return 0;
    v = v * 10 + static_cast<uint64_t>(c - '0');
  }
  return v;
}

}  // namespace

uint64_t availableMemoryBytes() {
  uint64_t physical = 0;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page_size > 0)
    physical = saturatingMul(static_cast<uint64_t>(pages), static_cast<uint64_t>(page_size));
  uint64_t limit = physical;
  for (const char* cgroup :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const uint64_t l = readLimit(cgroup);
    if (l > 0 && (limit == 0 || l < limit)) limit = l;
  }
  // An address-space limit (ulimit -v) caps what can be allocated too.
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    const uint64_t l = uint64_t(as.rlim_cur);
    if (l > 0 && (limit == 0 || l < limit)) limit = l;
  }
  return limit;
}

uint64_t defaultMemoryBudget() {
  const uint64_t available = availableMemoryBytes();
  return available > 0 ? available / 2 : uint64_t{4} << 30;
}

uint64_t resolveMemoryBudget(uint64_t requested) {
  return requested > 0 ? requested : defaultMemoryBudget();
}

}  // namespace tessera
