// ScopedFlushDenormals: inside the scope a denormal result is flushed to
// zero and a denormal input reads as zero; outside, the thread's previous
// mode (gradual underflow) is back.
#include <cstdint>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "core/denormals.h"

namespace tessera {
namespace {

// Through volatile copies, so the products happen at run time.
float product(float a, float b) {
  volatile float x = a, y = b;
  return x * y;
}

TEST(Denormals, FlushedInsideTheScopeAndRestoredAfter) {
  const float smallest_normal = std::numeric_limits<float>::min();
  const float denormal = smallest_normal / 4.0f;  // computed before the scope: gradual
  ASSERT_GT(denormal, 0.0f);
  ASSERT_LT(denormal, smallest_normal);
  EXPECT_GT(product(smallest_normal, 0.25f), 0.0f);
  {
    const ScopedFlushDenormals guard;
#if defined(__SSE__) || defined(__x86_64__)
    EXPECT_EQ(product(smallest_normal, 0.25f), 0.0f);  // a denormal result flushes
    EXPECT_EQ(product(denormal, 1e30f), 0.0f);         // a denormal input reads as zero
#endif
    EXPECT_EQ(product(2.0f, 3.0f), 6.0f);              // normal arithmetic untouched
    {
      const ScopedFlushDenormals nested;  // nesting keeps the mode
#if defined(__SSE__) || defined(__x86_64__)
      EXPECT_EQ(product(smallest_normal, 0.25f), 0.0f);
#endif
    }
#if defined(__SSE__) || defined(__x86_64__)
    EXPECT_EQ(product(smallest_normal, 0.25f), 0.0f);
#endif
  }
  const float after = product(smallest_normal, 0.25f);
  EXPECT_EQ(after, denormal);
  EXPECT_NE(product(denormal, 1e30f), 0.0f);
}

}  // namespace
}  // namespace tessera
