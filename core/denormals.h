// Flush-to-zero and denormals-are-zero for the current thread, for a scope.
//
// On x86 an operation whose input or result is denormal (below 1.2e-38 in
// float) can take a hundred cycles or more instead of a few. The SIMD
// lighting kernel makes them routinely (a specular power of a small base,
// the far tail of attenuation): measured on one thread, it ran at 0.34 G
// light-pixel evaluations/s with denormals and 0.73-0.95 G/s without
// (bench/results/lighting.md). Values that small are invisible in a
// colour, so the kernels run inside this guard; the exact scalar path
// (shadePoint) does not. The MXCSR register is per thread, so each task
// sets it for itself and restores the caller's mode when it ends.
#pragma once

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace tessera {

class ScopedFlushDenormals {
 public:
#if defined(__SSE__) || defined(__x86_64__)
  ScopedFlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }
#else
  ScopedFlushDenormals() = default;
#endif
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
#if defined(__SSE__) || defined(__x86_64__)
  static constexpr unsigned kFlushToZero = 0x8000;     // MXCSR.FZ: denormal results become 0
  static constexpr unsigned kDenormalsAreZero = 0x0040; // MXCSR.DAZ: denormal inputs read as 0
  unsigned saved_;
#endif
};

}  // namespace tessera
