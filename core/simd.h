// A width-agnostic SIMD vocabulary (after Intel's Masked Occlusion Culling):
// kernels are templates over one of these structs and are compiled once per
// instruction set, in their own translation unit with flags set only there
// (see lighting/CMakeLists.txt), then chosen at start-up by CPU detection.
//
//   Scalar   1 lane, any x86-64 (and any other CPU): the portable fallback
//   Avx2     8 lanes, AVX2 + FMA
//   Avx512   16 lanes, AVX-512F
//
// Every struct offers the same static functions; F is a float vector, M a
// lane mask, I an int32 vector. +, - and * work on F directly (GCC and Clang
// treat the intrinsic types as vector types).
//
// Lane masks as plain bits (bit i = lane i, uint32_t) serve the rasterizer:
// maskBits/signBits make them, loadMasked/storeMasked* touch only those
// lanes (unaligned addresses allowed), so a row segment at an image or tile
// edge never reads or writes a neighbour's pixels.
//
// Each kernel translation unit includes this header inside no namespace but
// its own code inside an ISA-specific namespace, so no inline function
// compiled with wider instructions can be picked by the linker for another.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace tessera::simd {

struct Scalar {
  static constexpr int kWidth = 1;
  using F = float;
  using M = bool;
  using I = int32_t;
  static F load(const float* p) { return *p; }
  static void store(float* p, F v) { *p = v; }
  static F set1(float v) { return v; }
  static F fma(F a, F b, F c) { return a * b + c; }
  static F min(F a, F b) { return a < b ? a : b; }
  static F max(F a, F b) { return a > b ? a : b; }
  static F div(F a, F b) { return a / b; }
  static F sqrt(F a) { return std::sqrt(a); }
  static F abs(F a) { return std::fabs(a); }
  static F rsqrt(F a) { return 1.0f / std::sqrt(a); }
  static F rcp(F a) { return 1.0f / a; }
  static F floor(F a) { return std::floor(a); }
  static M lt(F a, F b) { return a < b; }
  static M le(F a, F b) { return a <= b; }
  static M gt(F a, F b) { return a > b; }
  static M eq(F a, F b) { return a == b; }
  static M andM(M a, M b) { return a && b; }
  static M notM(M a) { return !a; }
  static bool any(M m) { return m; }
  static F select(M m, F t, F f) { return m ? t : f; }
  static I toInt(F a) { return int32_t(a); }  // truncates
  static F toFloat(I a) { return float(a); }
  static I bitsOf(F a) { I i; std::memcpy(&i, &a, 4); return i; }
  static F fromBits(I i) { F f; std::memcpy(&f, &i, 4); return f; }
  static I addI(I a, I b) { return a + b; }
  static I subI(I a, I b) { return a - b; }
  static I set1I(int32_t v) { return v; }
  static I andI(I a, I b) { return a & b; }
  static I orI(I a, I b) { return a | b; }
  static I srl23(I a) { return int32_t(uint32_t(a) >> 23); }
  static I sll23(I a) { return int32_t(uint32_t(a) << 23); }
  static I laneIndex() { return 0; }
  static I mulI(I a, I b) { return int32_t(uint32_t(a) * uint32_t(b)); }
  static uint32_t maskBits(M m) { return m ? 1u : 0u; }
  static uint32_t signBits(I a) { return a < 0 ? 1u : 0u; }
  static F loadMasked(const float* p, uint32_t bits) { return bits ? *p : 0.0f; }
  static void storeMasked(float* p, uint32_t bits, F v) { if (bits) *p = v; }
  static void storeMaskedI(uint32_t* p, uint32_t bits, I v) { if (bits) *p = uint32_t(v); }
  static I loadMaskedI(const uint32_t* p, uint32_t bits) { return bits ? int32_t(*p) : 0; }
  static I loadI(const uint32_t* p) { return int32_t(*p); }
  static void storeI(uint32_t* p, I v) { *p = uint32_t(v); }
  // base[index] in the lanes whose bit is set (nothing read elsewhere), 0 in the others.
  static F gatherMasked(const float* base, I index, uint32_t bits) {
    return bits ? base[index] : 0.0f;
  }
  static F maskZero(uint32_t bits, F v) { return bits ? v : 0.0f; }  // v where set, else 0
  static M ltU(I a, I b) { return uint32_t(a) < uint32_t(b); }  // unsigned a < b
  static M eqI(I a, I b) { return a == b; }
  static I selectI(M m, I t, I f) { return m ? t : f; }
  static I sllv(I a, I count) { return int32_t(uint32_t(a) << count); }  // count in [0, 31]
  static I srlv(I a, I count) { return int32_t(uint32_t(a) >> count); }  // count in [0, 31]
  static M orM(M a, M b) { return a || b; }
  static M nonZeroI(I a) { return a != 0; }
  // Stores the lanes whose bit is set, packed, at p; returns how many. May
  // write up to kWidth values: p needs room for them.
  static int compressStoreI(uint32_t* p, uint32_t bits, I v) {
    *p = uint32_t(v);  // unconditionally: p has room, and the count says what is kept
    return int(bits & 1u);
  }
};

#if defined(__AVX2__) && defined(__FMA__)
struct Avx2 {
  static constexpr int kWidth = 8;
  using F = __m256;
  using M = __m256;
  using I = __m256i;
  static F load(const float* p) { return _mm256_load_ps(p); }
  static void store(float* p, F v) { _mm256_store_ps(p, v); }
  static F set1(float v) { return _mm256_set1_ps(v); }
  static F fma(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }
  static F abs(F a) { return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF))); }
  static F rsqrt(F a) {  // 12-bit estimate + one Newton step: ~23 bits
    const F y = _mm256_rsqrt_ps(a);
    return y * fma(_mm256_set1_ps(-0.5f) * a, y * y, _mm256_set1_ps(1.5f));
  }
  static F rcp(F a) {
    const F y = _mm256_rcp_ps(a);
    return y * fma(-a, y, _mm256_set1_ps(2.0f));
  }
  static F floor(F a) { return _mm256_floor_ps(a); }
  static M lt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  static M le(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
  static M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static M eq(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
  static M andM(M a, M b) { return _mm256_and_ps(a, b); }
  static M notM(M a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
  static bool any(M m) { return _mm256_movemask_ps(m) != 0; }
  static F select(M m, F t, F f) { return _mm256_blendv_ps(f, t, m); }
  static I toInt(F a) { return _mm256_cvttps_epi32(a); }
  static F toFloat(I a) { return _mm256_cvtepi32_ps(a); }
  static I bitsOf(F a) { return _mm256_castps_si256(a); }
  static F fromBits(I i) { return _mm256_castsi256_ps(i); }
  static I addI(I a, I b) { return _mm256_add_epi32(a, b); }
  static I subI(I a, I b) { return _mm256_sub_epi32(a, b); }
  static I set1I(int32_t v) { return _mm256_set1_epi32(v); }
  static I andI(I a, I b) { return _mm256_and_si256(a, b); }
  static I orI(I a, I b) { return _mm256_or_si256(a, b); }
  static I srl23(I a) { return _mm256_srli_epi32(a, 23); }
  static I sll23(I a) { return _mm256_slli_epi32(a, 23); }
  static I laneIndex() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
  static I mulI(I a, I b) { return _mm256_mullo_epi32(a, b); }
  static uint32_t maskBits(M m) { return uint32_t(_mm256_movemask_ps(m)); }
  static uint32_t signBits(I a) { return uint32_t(_mm256_movemask_ps(_mm256_castsi256_ps(a))); }
  static I laneMask(uint32_t bits) {  // all ones in the lanes whose bit is set
    const I lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    return _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(bits)), lane_bit), lane_bit);
  }
  static F loadMasked(const float* p, uint32_t bits) { return _mm256_maskload_ps(p, laneMask(bits)); }
  static void storeMasked(float* p, uint32_t bits, F v) { _mm256_maskstore_ps(p, laneMask(bits), v); }
  static void storeMaskedI(uint32_t* p, uint32_t bits, I v) {
    _mm256_maskstore_epi32(reinterpret_cast<int*>(p), laneMask(bits), v);
  }
  static I loadMaskedI(const uint32_t* p, uint32_t bits) {
    return _mm256_maskload_epi32(reinterpret_cast<const int*>(p), laneMask(bits));
  }
  static I loadI(const uint32_t* p) {
    return _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
  }
  static void storeI(uint32_t* p, I v) { _mm256_store_si256(reinterpret_cast<__m256i*>(p), v); }
  static F gatherMasked(const float* base, I index, uint32_t bits) {
    return _mm256_mask_i32gather_ps(_mm256_setzero_ps(), base, index,
                                    _mm256_castsi256_ps(laneMask(bits)), 4);
  }
  static F maskZero(uint32_t bits, F v) { return _mm256_and_ps(v, _mm256_castsi256_ps(laneMask(bits))); }
  static M ltU(I a, I b) {  // AVX2 compares signed only: flip the sign bits
    const I s = _mm256_set1_epi32(INT32_MIN);
    return _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_xor_si256(b, s), _mm256_xor_si256(a, s)));
  }
  static M eqI(I a, I b) { return _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)); }
  static I selectI(M m, I t, I f) { return _mm256_blendv_epi8(f, t, _mm256_castps_si256(m)); }
  static I sllv(I a, I count) { return _mm256_sllv_epi32(a, count); }
  static I srlv(I a, I count) { return _mm256_srlv_epi32(a, count); }
  static M orM(M a, M b) { return _mm256_or_ps(a, b); }
  static M nonZeroI(I a) {
    return _mm256_castsi256_ps(_mm256_xor_si256(_mm256_cmpeq_epi32(a, _mm256_setzero_si256()),
                                                _mm256_set1_epi32(-1)));
  }
  static int compressStoreI(uint32_t* p, uint32_t bits, I v) {  // AVX2 has no compress
    alignas(32) uint32_t lanes[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
    int n = 0;
    for (; bits; bits &= bits - 1) p[n++] = lanes[__builtin_ctz(bits)];
    return n;
  }
};
#endif

#if defined(__AVX512F__)
struct Avx512 {
  static constexpr int kWidth = 16;
  using F = __m512;
  using M = __mmask16;
  using I = __m512i;
  static F load(const float* p) { return _mm512_load_ps(p); }
  static void store(float* p, F v) { _mm512_store_ps(p, v); }
  static F set1(float v) { return _mm512_set1_ps(v); }
  static F fma(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }
  static F min(F a, F b) { return _mm512_min_ps(a, b); }
  static F max(F a, F b) { return _mm512_max_ps(a, b); }
  static F div(F a, F b) { return _mm512_div_ps(a, b); }
  static F sqrt(F a) { return _mm512_sqrt_ps(a); }
  static F abs(F a) {
    const __m512i magnitude = _mm512_set1_epi32(0x7FFFFFFF);
    return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), magnitude));
  }
  static F rsqrt(F a) {  // 14-bit estimate + one Newton step: ~24 bits
    const F y = _mm512_rsqrt14_ps(a);
    return y * fma(_mm512_set1_ps(-0.5f) * a, y * y, _mm512_set1_ps(1.5f));
  }
  static F rcp(F a) {
    const F y = _mm512_rcp14_ps(a);
    return y * fma(-a, y, _mm512_set1_ps(2.0f));
  }
  static F floor(F a) { return _mm512_roundscale_ps(a, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC); }
  static M lt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  static M le(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
  static M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static M eq(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
  static M andM(M a, M b) { return M(a & b); }
  static M notM(M a) { return M(~a); }
  static bool any(M m) { return m != 0; }
  static F select(M m, F t, F f) { return _mm512_mask_blend_ps(m, f, t); }
  static I toInt(F a) { return _mm512_cvttps_epi32(a); }
  static F toFloat(I a) { return _mm512_cvtepi32_ps(a); }
  static I bitsOf(F a) { return _mm512_castps_si512(a); }
  static F fromBits(I i) { return _mm512_castsi512_ps(i); }
  static I addI(I a, I b) { return _mm512_add_epi32(a, b); }
  static I subI(I a, I b) { return _mm512_sub_epi32(a, b); }
  static I set1I(int32_t v) { return _mm512_set1_epi32(v); }
  static I andI(I a, I b) { return _mm512_and_si512(a, b); }
  static I orI(I a, I b) { return _mm512_or_si512(a, b); }
  static I srl23(I a) { return _mm512_srli_epi32(a, 23); }
  static I sll23(I a) { return _mm512_slli_epi32(a, 23); }
  static I laneIndex() {
    return _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  }
  static I mulI(I a, I b) { return _mm512_mullo_epi32(a, b); }
  static uint32_t maskBits(M m) { return uint32_t(m); }
  static uint32_t signBits(I a) { return uint32_t(_mm512_cmplt_epi32_mask(a, _mm512_setzero_si512())); }
  static F loadMasked(const float* p, uint32_t bits) { return _mm512_maskz_loadu_ps(__mmask16(bits), p); }
  static void storeMasked(float* p, uint32_t bits, F v) { _mm512_mask_storeu_ps(p, __mmask16(bits), v); }
  static void storeMaskedI(uint32_t* p, uint32_t bits, I v) {
    _mm512_mask_storeu_epi32(p, __mmask16(bits), v);
  }
  static I loadMaskedI(const uint32_t* p, uint32_t bits) {
    return _mm512_maskz_loadu_epi32(__mmask16(bits), p);
  }
  static I loadI(const uint32_t* p) { return _mm512_load_si512(p); }
  static void storeI(uint32_t* p, I v) { _mm512_store_si512(p, v); }
  static F gatherMasked(const float* base, I index, uint32_t bits) {
    return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), __mmask16(bits), index, base, 4);
  }
  static F maskZero(uint32_t bits, F v) { return _mm512_maskz_mov_ps(__mmask16(bits), v); }
  static M ltU(I a, I b) { return _mm512_cmplt_epu32_mask(a, b); }
  static M eqI(I a, I b) { return _mm512_cmpeq_epi32_mask(a, b); }
  static I selectI(M m, I t, I f) { return _mm512_mask_blend_epi32(m, f, t); }
  static I sllv(I a, I count) { return _mm512_sllv_epi32(a, count); }
  static I srlv(I a, I count) { return _mm512_srlv_epi32(a, count); }
  static M orM(M a, M b) { return M(a | b); }
  static M nonZeroI(I a) { return _mm512_test_epi32_mask(a, a); }
  static int compressStoreI(uint32_t* p, uint32_t bits, I v) {
    // Compressed in a register, stored whole: the memory form of vpcompressd
    // is microcoded and slow on AMD's cores.
    _mm512_storeu_si512(p, _mm512_maskz_compress_epi32(__mmask16(bits), v));
    return __builtin_popcount(bits);
  }
};
#endif

// Bits of the first min(n, kWidth) lanes: a row segment that ends n pixels
// (or tiles) on.
template <class V>
inline uint32_t leadingLanes(int n) {
  static_assert(V::kWidth < 32);
  return (1u << (n < V::kWidth ? n : V::kWidth)) - 1u;
}

}  // namespace tessera::simd
