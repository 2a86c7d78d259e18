// 16 independent FMA chains in __m256 (compiled with avx2 flags only here).
// The accumulators are 16 named variables, not an array: GCC kept an array
// in memory, which made the loop store-forwarding bound at a third of peak.
#include <immintrin.h>

namespace tessera::bench {

float fmaChainsAvx2(long iterations) {
  const __m256 a = _mm256_set1_ps(0.999999f), b = _mm256_set1_ps(1e-7f);
#define TESSERA_ACC(k) __m256 acc##k = _mm256_set1_ps(float(k));
  TESSERA_ACC(0) TESSERA_ACC(1) TESSERA_ACC(2) TESSERA_ACC(3) TESSERA_ACC(4) TESSERA_ACC(5)
  TESSERA_ACC(6) TESSERA_ACC(7) TESSERA_ACC(8) TESSERA_ACC(9) TESSERA_ACC(10) TESSERA_ACC(11)
  TESSERA_ACC(12) TESSERA_ACC(13) TESSERA_ACC(14) TESSERA_ACC(15)
#undef TESSERA_ACC
  for (long i = 0; i < iterations; ++i) {
#define TESSERA_FMA(k) acc##k = _mm256_fmadd_ps(acc##k, a, b);
    TESSERA_FMA(0) TESSERA_FMA(1) TESSERA_FMA(2) TESSERA_FMA(3) TESSERA_FMA(4) TESSERA_FMA(5)
    TESSERA_FMA(6) TESSERA_FMA(7) TESSERA_FMA(8) TESSERA_FMA(9) TESSERA_FMA(10) TESSERA_FMA(11)
    TESSERA_FMA(12) TESSERA_FMA(13) TESSERA_FMA(14) TESSERA_FMA(15)
#undef TESSERA_FMA
  }
  const __m256 s0 = _mm256_add_ps(_mm256_add_ps(acc0, acc1), _mm256_add_ps(acc2, acc3));
  const __m256 s1 = _mm256_add_ps(_mm256_add_ps(acc4, acc5), _mm256_add_ps(acc6, acc7));
  const __m256 s2 = _mm256_add_ps(_mm256_add_ps(acc8, acc9), _mm256_add_ps(acc10, acc11));
  const __m256 s3 = _mm256_add_ps(_mm256_add_ps(acc12, acc13), _mm256_add_ps(acc14, acc15));
  const __m256 sum = _mm256_add_ps(_mm256_add_ps(s0, s1), _mm256_add_ps(s2, s3));
  float out[sizeof(__m256) / 4];
  _mm256_storeu_ps(out, sum);
  return out[0];
}

}  // namespace tessera::bench
