// 16 independent FMA chains in __m512 (compiled with avx512 flags only here).
#include <immintrin.h>

namespace tessera::bench {

float fmaChainsAvx512(long iterations) {
  __m512 acc[16];
  for (int k = 0; k < 16; ++k) acc[k] = _mm512_set1_ps(float(k));
  const __m512 a = _mm512_set1_ps(0.999999f), b = _mm512_set1_ps(1e-7f);
  for (long i = 0; i < iterations; ++i) {
    for (int k = 0; k < 16; ++k) acc[k] = _mm512_fmadd_ps(acc[k], a, b);
  }
  __m512 sum = acc[0];
  for (int k = 1; k < 16; ++k) sum = _mm512_add_ps(sum, acc[k]);
  float out[sizeof(__m512) / 4];
  _mm512_storeu_ps(out, sum);
  return out[0];
}

}  // namespace tessera::bench
