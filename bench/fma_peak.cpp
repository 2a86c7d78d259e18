#include "fma_peak.h"

#include <atomic>
#include <chrono>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/cpu_features.h"

namespace tessera::bench {

// In fma_peak_avx512.cpp / fma_peak_avx2.cpp (compiled with their flags):
// runs `iterations` of 16 independent FMA chains and returns a value that
// depends on all of them (so nothing is optimised away).
// Only x86-64 builds have them (bench/CMakeLists.txt); elsewhere the peak is 0.
#if defined(__x86_64__)
float fmaChainsAvx512(long iterations);
float fmaChainsAvx2(long iterations);
#else
inline float fmaChainsAvx512(long) { return 0.0f; }
inline float fmaChainsAvx2(long) { return 0.0f; }
#endif

FmaPeak measureFmaPeak(double seconds) {
#if defined(__x86_64__)
  const bool avx512 = cpuHasAvx512f();
  const bool avx2 = cpuHasAvx2Fma();
#else
  const bool avx512 = false, avx2 = false;
#endif
  if (!avx512 && !avx2) return {0.0, "none"};
  const int lanes = avx512 ? 16 : 8;
  const int threads = tbb::this_task_arena::max_concurrency();
  const long iterations = 20'000'000;  // ~0.1 s per thread at 4 GHz with 2 FMA pipes
  double best = 0.0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::atomic<float> sink{0.0f};
  do {
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(0, threads, [&](int) {
      sink = sink + (avx512 ? fmaChainsAvx512(iterations) : fmaChainsAvx2(iterations));
    }, tbb::static_partitioner());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double flops = double(threads) * double(iterations) * 16.0 * lanes * 2.0;
    best = std::max(best, flops / s * 1e-9);
  } while (std::chrono::steady_clock::now() < deadline);
  return {best, avx512 ? "avx512" : "avx2"};
}

}  // namespace tessera::bench
