// displayRow8Scalar (output/display_transform.cpp) eight pixels at a time,
// in double with AVX-512F (flags on this file only, output/CMakeLists.txt).
// Every expression repeats one of output/tonemap.cpp's or
// output/srgb_quantize.h's, operation for operation and in the same order,
// without contraction (-ffp-contract=off here and on tonemap.cpp), so each
// lane gets the scalar code's bits; tests compare the two byte for byte.
//
// GCC 12 reports its own _mm512_undefined_* placeholders inside the
// intrinsics as uninitialized once they are inlined (GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <array>
#include <cstdint>
#include <cstring>

#include "output/display_transform_kernel.h"
#include "output/srgb_quantize.h"
#include "output/tonemap.h"

namespace tessera {
namespace {

constexpr int kLanes = 8;

// Srgb8Table::first widened to 32 bits, for a dword gather (a byte table
// read as dwords would run past its end at the last bucket).
struct WideFirst {
  alignas(64) std::array<int32_t, Srgb8Table::kBuckets> code;
};
const WideFirst& wideFirst() {
  static const WideFirst wide = [] {
    WideFirst w;
    const Srgb8Table& t = srgb8Table();
    for (int b = 0; b < Srgb8Table::kBuckets; ++b) w.code[size_t(b)] = t.first[size_t(b)];
    return w;
  }();
  return wide;
}

struct Rgb {
  __m512d x, y, z;
};

// finiteNonNegative(double(v) * scale): !(x > 0) (negatives, NaN, zeros)
// gives +0, and min(x, 1e30) picks x unless 1e30 < x, as std::min does.
inline __m512d exposed(const float* p, __m512d scale) {
  const __m512d x = _mm512_mul_pd(_mm512_cvtps_pd(_mm256_loadu_ps(p)), scale);
  const __mmask8 positive = _mm512_cmp_pd_mask(x, _mm512_setzero_pd(), _CMP_GT_OQ);
  return _mm512_maskz_mov_pd(positive, _mm512_min_pd(x, _mm512_set1_pd(1e30)));
}

// glm::clamp(v, 0, 1) of a value that is never NaN here.
inline __m512d clamp01(__m512d v) {
  return _mm512_min_pd(_mm512_max_pd(v, _mm512_setzero_pd()), _mm512_set1_pd(1.0));
}

template <Tonemap op>
inline Rgb tonemap(Rgb c);

template <>
inline Rgb tonemap<Tonemap::None>(Rgb c) {
  return {clamp01(c.x), clamp01(c.y), clamp01(c.z)};
}

// tonemapNeutral: the compressed side is computed in every lane (lanes at
// or below Ks may make inf or NaN there, never seen) and blended in where
// peak > ks; the other lanes keep c unclamped, as the early return does.
template <>
inline Rgb tonemap<Tonemap::Neutral>(Rgb c) {
  constexpr double ks = kNeutralStartCompression;
  constexpr double kd = kNeutralDesaturation;
  const __m512d peak = _mm512_max_pd(_mm512_max_pd(c.x, c.y), c.z);
  const __mmask8 compress = _mm512_cmp_pd_mask(peak, _mm512_set1_pd(ks), _CMP_NLE_UQ);
  if (compress == 0) return c;  // most pixels of a frame
  const __m512d one = _mm512_set1_pd(1.0);
  // 1.0 - (1.0 - ks) * (1.0 - ks) / (peak + 1.0 - 2.0 * ks)
  const __m512d new_peak = _mm512_sub_pd(
      one, _mm512_div_pd(_mm512_set1_pd((1.0 - ks) * (1.0 - ks)),
                         _mm512_sub_pd(_mm512_add_pd(peak, one), _mm512_set1_pd(2.0 * ks))));
  // 1.0 / (kd * (peak - new_peak) + 1.0)
  const __m512d g = _mm512_div_pd(
      one, _mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(kd), _mm512_sub_pd(peak, new_peak)), one));
  // c * (new_peak / peak) * g + new_peak * (1.0 - g), then the clamp
  const __m512d ratio = _mm512_div_pd(new_peak, peak);
  const __m512d white = _mm512_mul_pd(new_peak, _mm512_sub_pd(one, g));
  auto channel = [&](__m512d v) {
    const __m512d out = _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(v, ratio), g), white);
    return _mm512_mask_mov_pd(v, compress, clamp01(out));
  };
  return {channel(c.x), channel(c.y), channel(c.z)};
}

// tonemapReinhard: c / (1.0 + c), no clamp.
template <>
inline Rgb tonemap<Tonemap::Reinhard>(Rgb c) {
  const __m512d one = _mm512_set1_pd(1.0);
  auto channel = [&](__m512d v) { return _mm512_div_pd(v, _mm512_add_pd(one, v)); };
  return {channel(c.x), channel(c.y), channel(c.z)};
}

// tonemapAces: (c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14),
// then the clamp.
template <>
inline Rgb tonemap<Tonemap::Aces>(Rgb c) {
  auto channel = [](__m512d v) {
    const __m512d num = _mm512_mul_pd(
        v, _mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(2.51), v), _mm512_set1_pd(0.03)));
    const __m512d den = _mm512_add_pd(
        _mm512_mul_pd(v, _mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(2.43), v),
                                       _mm512_set1_pd(0.59))),
        _mm512_set1_pd(0.14));
    return clamp01(_mm512_div_pd(num, den));
  };
  return {channel(c.x), channel(c.y), channel(c.z)};
}

// srgbQuantize8: v clamped to [0, 1] (NaN: 0), its bucket (v * 4096 is
// exact, truncated, at most 4095), the bucket's first code gathered, plus
// one where the code's threshold t[code] <= v.
inline __m256i quantize(__m512d x, const int32_t* first, const double* t) {
  const __mmask8 positive = _mm512_cmp_pd_mask(x, _mm512_setzero_pd(), _CMP_GT_OQ);
  const __m512d v = _mm512_maskz_mov_pd(positive, _mm512_min_pd(x, _mm512_set1_pd(1.0)));
  const __m256i bucket =
      _mm256_min_epi32(_mm512_cvttpd_epi32(_mm512_mul_pd(v, _mm512_set1_pd(Srgb8Table::kBuckets))),
                       _mm256_set1_epi32(Srgb8Table::kBuckets - 1));
  const __m256i code = _mm256_i32gather_epi32(first, bucket, 4);
  const __mmask8 reached = _mm512_cmp_pd_mask(_mm512_i32gather_pd(code, t, 8), v, _CMP_LE_OQ);
  return _mm256_add_epi32(code, _mm512_cvtepi64_epi32(_mm512_maskz_set1_epi64(reached, 1)));
}

// Eight pixels' codes (0..255 per lane) into 24 bytes r0 g0 b0 r1 ...: the
// red and green codes narrowed into one vector, blue into another, then
// byte shuffles (index -1: zero) merged by OR.
inline void storeInterleaved(__m256i r, __m256i g, __m256i b, unsigned char* out) {
  const __m128i rg = _mm512_cvtepi32_epi8(_mm512_inserti64x4(_mm512_castsi256_si512(r), g, 1));
  const __m128i bb = _mm512_cvtepi32_epi8(_mm512_zextsi256_si512(b));
  // Output byte p is channel p % 3 of pixel p / 3: red at rg[i], green at
  // rg[8 + i], blue at bb[i].
  const __m128i rg_lo = _mm_setr_epi8(0, 8, -1, 1, 9, -1, 2, 10, -1, 3, 11, -1, 4, 12, -1, 5);
  const __m128i b_lo = _mm_setr_epi8(-1, -1, 0, -1, -1, 1, -1, -1, 2, -1, -1, 3, -1, -1, 4, -1);
  const __m128i rg_hi = _mm_setr_epi8(13, -1, 6, 14, -1, 7, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i b_hi = _mm_setr_epi8(-1, 5, -1, -1, 6, -1, -1, 7, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i lo = _mm_or_si128(_mm_shuffle_epi8(rg, rg_lo), _mm_shuffle_epi8(bb, b_lo));
  const __m128i hi = _mm_or_si128(_mm_shuffle_epi8(rg, rg_hi), _mm_shuffle_epi8(bb, b_hi));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out), lo);
  _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 16), hi);
}

template <Tonemap op>
inline void eightPixels(const float* r, const float* g, const float* b, __m512d scale,
                        const int32_t* first, const double* t, unsigned char* out) {
  const Rgb mapped = tonemap<op>({exposed(r, scale), exposed(g, scale), exposed(b, scale)});
  storeInterleaved(quantize(mapped.x, first, t), quantize(mapped.y, first, t),
                   quantize(mapped.z, first, t), out);
}

template <Tonemap op>
void row(double scale_value, const float* r, const float* g, const float* b, std::size_t n,
         unsigned char* out) {
  const int32_t* first = wideFirst().code.data();
  const double* t = srgb8Table().t.data();
  const __m512d scale = _mm512_set1_pd(scale_value);
  std::size_t x = 0;
  for (; x + kLanes <= n; x += kLanes)
    eightPixels<op>(r + x, g + x, b + x, scale, first, t, out + 3 * x);
  if (x == n) return;
  // The last 1..7 pixels through the same kernel, padded with zeros.
  const std::size_t left = n - x;
  float pr[kLanes] = {}, pg[kLanes] = {}, pb[kLanes] = {};
  std::memcpy(pr, r + x, left * sizeof(float));
  std::memcpy(pg, g + x, left * sizeof(float));
  std::memcpy(pb, b + x, left * sizeof(float));
  unsigned char bytes[3 * kLanes];
  eightPixels<op>(pr, pg, pb, scale, first, t, bytes);
  std::memcpy(out + 3 * x, bytes, 3 * left);
}

}  // namespace

void displayColors8Avx512(Tonemap op, double scale_value, const float* r, const float* g,
                          const float* b, double* out) {
  const __m512d scale = _mm512_set1_pd(scale_value);
  const Rgb c = {exposed(r, scale), exposed(g, scale), exposed(b, scale)};
  Rgb mapped = tonemap<Tonemap::None>(c);
  switch (op) {
    case Tonemap::None: break;
    case Tonemap::Neutral: mapped = tonemap<Tonemap::Neutral>(c); break;
    case Tonemap::Reinhard: mapped = tonemap<Tonemap::Reinhard>(c); break;
    case Tonemap::Aces: mapped = tonemap<Tonemap::Aces>(c); break;
  }
  _mm512_storeu_pd(out, mapped.x);
  _mm512_storeu_pd(out + kLanes, mapped.y);
  _mm512_storeu_pd(out + 2 * kLanes, mapped.z);
}

void displayRow8Avx512(Tonemap op, double scale, const float* r, const float* g, const float* b,
                       std::size_t n, unsigned char* out) {
  switch (op) {
    case Tonemap::None: return row<Tonemap::None>(scale, r, g, b, n, out);
    case Tonemap::Neutral: return row<Tonemap::Neutral>(scale, r, g, b, n, out);
    case Tonemap::Reinhard: return row<Tonemap::Reinhard>(scale, r, g, b, n, out);
    case Tonemap::Aces: return row<Tonemap::Aces>(scale, r, g, b, n, out);
  }
  // applyTonemap's fallback for a value outside the enum (writePng refuses one).
  row<Tonemap::None>(scale, r, g, b, n, out);
}

}  // namespace tessera
