// 16 independent FMA chains in __m256 (compiled with avx2 flags only here).
#include <immintrin.h>

namespace tessera::bench {

float fmaChainsAvx2(long iterations) {
  __m256 acc[16];
  for (int k = 0; k < 16; ++k) acc[k] = _mm256_set1_ps(float(k));
  const __m256 a = _mm256_set1_ps(0.999999f), b = _mm256_set1_ps(1e-7f);
  for (long i = 0; i < iterations; ++i) {
    for (int k = 0; k < 16; ++k) acc[k] = _mm256_fmadd_ps(acc[k], a, b);
  }
  __m256 sum = acc[0];
  for (int k = 1; k < 16; ++k) sum = _mm256_add_ps(sum, acc[k]);
  float out[sizeof(__m256) / 4];
  _mm256_storeu_ps(out, sum);
  return out[0];
}

}  // namespace tessera::bench
