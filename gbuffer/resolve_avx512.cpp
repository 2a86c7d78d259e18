// The resolve kernel for AVX-512 (flags on this file only, in
// gbuffer/CMakeLists.txt). Every expression mirrors one in resolveTile's
// scalar loop (gbuffer/resolve.cpp); the comments name it.
// GCC 12 reports its own _mm512_undefined_* placeholders inside the
// intrinsics as uninitialized once they are inlined (GCC bug 105593); the
// pragma covers the header's lines only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "gbuffer/resolve_kernel.h"

namespace tessera::raster {
namespace {

// glm::dot of 3-vectors: (x*x' + y*y') + z*z'.
inline __m512d dot3(__m512d ax, __m512d ay, __m512d az, __m512d bx, __m512d by, __m512d bz) {
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ax, bx), _mm512_mul_pd(ay, by)),
                       _mm512_mul_pd(az, bz));
}
inline __m256 dot3(__m256 ax, __m256 ay, __m256 az, __m256 bx, __m256 by, __m256 bz) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ax, bx), _mm256_mul_ps(ay, by)),
                       _mm256_mul_ps(az, bz));
}

// The primitive entries of a group of 8 pixels (at most one per lane):
// each field is a broadcast of the first entry's value, then each further
// entry's value blended into its lanes. Per lane that is exactly the value
// the scalar path reads, and for the 1-3 primitives a group of small
// triangles shows it is far cheaper than gathers (measured slower than the
// scalar code) or the scalar path itself. Groups of more entries pay a
// blend per entry; sending them to the scalar path (as when this was 4)
// cost more than all the textured SIMD lanes together on DamagedHelmet (8%
// of its textured pixels at ten times the cost).
constexpr int kMaxEntries = 8;
struct GroupEntries {
  const char* entry[kMaxEntries];
  __mmask8 lanes[kMaxEntries];      // the lanes showing entry j
  __m256 lane_mask[kMaxEntries];    // the same as float vector masks
  int count = 0;
  __m512d d(size_t field) const {
    __m512d v = _mm512_set1_pd(*reinterpret_cast<const double*>(entry[0] + field));
    for (int j = 1; j < count; ++j)
      v = _mm512_mask_mov_pd(v, lanes[j], _mm512_set1_pd(*reinterpret_cast<const double*>(entry[j] + field)));
    return v;
  }
  __m256 f(size_t field) const {
    __m256 v = _mm256_set1_ps(*reinterpret_cast<const float*>(entry[0] + field));
    for (int j = 1; j < count; ++j)
      v = _mm256_blendv_ps(v, _mm256_set1_ps(*reinterpret_cast<const float*>(entry[j] + field)),
                           lane_mask[j]);
    return v;
  }
};

constexpr size_t kDouble = sizeof(double), kFloat = sizeof(float);

// ---------------------------------------------------------------------------
// Texture sampling, 8 lanes: scene/texture_sampling.h's sampleSlot with every
// expression in the same order (no contraction), so each lane gets the
// scalar sampler's bits. Texels come from masked gathers (inactive lanes
// read nothing); sRGB codes through kSrgbToLinear, gathered too.

inline __m256 select(__m256 mask, __m256 if_true, __m256 if_false) {
  return _mm256_blendv_ps(if_false, if_true, mask);
}
inline __m256i select(__m256i mask, __m256i if_true, __m256i if_false) {
  return _mm256_blendv_epi8(if_false, if_true, mask);
}
inline __m256 mix(__m256 a, __m256 b, __m256 t) {  // glm::mix: a * (1 - t) + b * t
  return _mm256_add_ps(_mm256_mul_ps(a, _mm256_sub_ps(_mm256_set1_ps(1.0f), t)), _mm256_mul_ps(b, t));
}

// i mod n rounded toward minus infinity, exact in double for any int32 i.
inline __m256i floorMod(__m256i i, __m256i n) {
  const __m512d id = _mm512_cvtepi32_pd(i), nd = _mm512_cvtepi32_pd(n);
  const __m512d q =
      _mm512_roundscale_pd(_mm512_div_pd(id, nd), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  return _mm512_cvtpd_epi32(_mm512_sub_pd(id, _mm512_mul_pd(q, nd)));
}

// texture_detail::wrapIndex: indices already in [0, n) (nearly all) stay.
inline __m256i wrapIndex(__m256i i, __m256i n, Wrap w) {
  const __m256i sign = _mm256_set1_epi32(INT32_MIN);
  const __m256i inside = _mm256_cmpgt_epi32(_mm256_xor_si256(n, sign), _mm256_xor_si256(i, sign));
  if (_mm256_movemask_epi8(inside) == -1) return i;
  const __m256i one = _mm256_set1_epi32(1);
  switch (w) {
    case Wrap::ClampToEdge:
      return _mm256_max_epi32(_mm256_min_epi32(i, _mm256_sub_epi32(n, one)), _mm256_setzero_si256());
    case Wrap::MirroredRepeat: {
      const __m256i period = _mm256_add_epi32(n, n);
      const __m256i k = floorMod(i, period);
      return select(_mm256_cmpgt_epi32(n, k), k, _mm256_sub_epi32(_mm256_sub_epi32(period, one), k));
    }
    case Wrap::Repeat:
    default: return floorMod(i, n);
  }
}

// texture_detail::reduce.
inline __m256 reduce(__m256 t, Wrap w) {
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256 a = _mm256_and_ps(t, abs_mask);
  const __m256 big = _mm256_cmp_ps(a, _mm256_set1_ps(float(1 << 20)), _CMP_NLT_UQ);
  if (_mm256_movemask_ps(big) == 0) return t;
  const __m256 finite = _mm256_cmp_ps(a, _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ);
  __m256 r;
  if (w == Wrap::ClampToEdge) {
    r = select(_mm256_cmp_ps(t, _mm256_setzero_ps(), _CMP_LT_OQ), _mm256_setzero_ps(), _mm256_set1_ps(1.0f));
  } else {  // std::fmod(t, 2.0f), exact: t - 2 trunc(t / 2)
    const __m256 half = _mm256_round_ps(_mm256_mul_ps(t, _mm256_set1_ps(0.5f)), _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
    r = _mm256_sub_ps(t, _mm256_mul_ps(half, _mm256_set1_ps(2.0f)));
  }
  r = _mm256_and_ps(r, finite);  // not finite: 0
  return select(big, r, t);
}

// 16 lanes from two halves of 8: the first's in the low half, the second's
// in the high half (128-bit lanes 0, 1 of each).
inline __m512 both(__m256 first, __m256 second) {
  return _mm512_shuffle_f32x4(_mm512_castps256_ps512(first), _mm512_castps256_ps512(second), 0x44);
}
inline __m512i both(__m256i first, __m256i second) {
  return _mm512_shuffle_i32x4(_mm512_castsi256_si512(first), _mm512_castsi256_si512(second), 0x44);
}
inline __m256i upper(__m512i v) { return _mm512_extracti64x4_epi64(v, 1); }
inline __m256 upper(__m512 v) { return _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)); }

// wrapIndex on 16 lanes: indices already in [0, n) (nearly all) stay; the
// rest wrap as the 8-lane version wraps each half.
inline __m512i wrapIndex(__m512i i, __m512i n, Wrap w) {
  if (_mm512_cmplt_epu32_mask(i, n) == 0xffff) return i;
  return both(wrapIndex(_mm512_castsi512_si256(i), _mm512_castsi512_si256(n), w),
              wrapIndex(upper(i), upper(n), w));
}

// Where one slot's lanes read: up to two levels (f blends the second), per
// level the byte offsets of the bilinear quad's texels (x0 y0, x1 y0, x0 y1,
// x1 y1) and its fractions; a nearest lane reads one texel four times with
// zero fractions, which the blends return exactly. 16 lanes: the first
// level's 8 in the low half, the second's in the high half (when second;
// otherwise it repeats the first and is not read).
struct Taps {
  __m512i offset[4];
  __m512 ax, ay;
  __m256 f;
  bool second = false;  // some lane blends the second level
};

// The slot's uv and derivatives after its transform (sampleSlot).
struct SlotUv {
  __m256 u, v, dudx, dvdx, dudy, dvdy;
};
inline SlotUv transformUv(const TextureSlot& slot, SlotUv in) {
  if (!slot.transformed) return in;
  const float* m = slot.m;
  const __m256 m0 = _mm256_set1_ps(m[0]), m1 = _mm256_set1_ps(m[1]), m2 = _mm256_set1_ps(m[2]);
  const __m256 m3 = _mm256_set1_ps(m[3]), m4 = _mm256_set1_ps(m[4]), m5 = _mm256_set1_ps(m[5]);
  auto lin = [](__m256 a, __m256 x, __m256 b, __m256 y) {
    return _mm256_add_ps(_mm256_mul_ps(a, x), _mm256_mul_ps(b, y));
  };
  SlotUv out;
  out.u = _mm256_add_ps(lin(m0, in.u, m1, in.v), m2);
  out.v = _mm256_add_ps(lin(m3, in.u, m4, in.v), m5);
  out.dudx = lin(m0, in.dudx, m1, in.dvdx);
  out.dvdx = lin(m3, in.dudx, m4, in.dvdx);
  out.dudy = lin(m0, in.dudy, m1, in.dvdy);
  out.dvdy = lin(m3, in.dudy, m4, in.dvdy);
  return out;
}

// The last rho^2 whose log2 was taken, per lane, and its lod: slots of the
// same size on the same uv share it (the helmet's four textures do).
struct LodCache {
  alignas(32) float rho2[8];
  alignas(32) float lod[8];
  float max_level = -1.0f;
  __mmask8 valid = 0;
};

Taps computeTaps(const TextureSlot& slot, const SlotUv& uv, __mmask8 active, LodCache& cache) {
  const Texture& t = *slot.texture;
  const Sampler& s = slot.sampler;
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  // sampleTexture: rho^2 = fmax(|dx|^2, |dy|^2) in level-0 texels.
  const __m256 w = _mm256_set1_ps(float(slot.level_width[0])), h = _mm256_set1_ps(float(slot.level_height[0]));
  const __m256 rx = _mm256_mul_ps(uv.dudx, w), ry = _mm256_mul_ps(uv.dvdx, h);
  const __m256 qx = _mm256_mul_ps(uv.dudy, w), qy = _mm256_mul_ps(uv.dvdy, h);
  const __m256 a2 = _mm256_add_ps(_mm256_mul_ps(rx, rx), _mm256_mul_ps(ry, ry));
  const __m256 b2 = _mm256_add_ps(_mm256_mul_ps(qx, qx), _mm256_mul_ps(qy, qy));
  // std::fmax: the other operand where one is NaN (max_ps returns b2 then).
  const __m256 rho2 = select(_mm256_cmp_ps(b2, b2, _CMP_UNORD_Q), a2, _mm256_max_ps(a2, b2));
  const __m256 minify = _mm256_cmp_ps(rho2, one, _CMP_GT_OQ);
  const __mmask8 minifying = __mmask8(_mm256_movemask_ps(minify)) & active;
  const int levels = int(t.levels.size());
  __m256i l0 = _mm256_setzero_si256(), l1 = l0;
  __m256 f = zero;
  Taps taps;
  if (minifying != 0 && s.mipmaps && levels > 1) {
    // lod = fmin(0.5 log2(rho^2), last level), log2 per lane as the scalar code calls it.
    const float max_level = float(levels - 1);
    if (cache.max_level != max_level) {
      cache.valid = 0;
      cache.max_level = max_level;
    }
    alignas(32) float r2[8], lod[8];
    _mm256_store_ps(r2, rho2);
    for (int i = 0; i < 8; ++i) {
      lod[i] = 0.0f;
      if (!(minifying >> i & 1)) continue;
      if ((cache.valid >> i & 1) && cache.max_level == max_level &&
          __builtin_memcmp(&cache.rho2[i], &r2[i], sizeof(float)) == 0) {
        lod[i] = cache.lod[i];
        continue;
      }
      // std::fmin without its call: r2 > 1 here, so the log is positive
      // (+inf for an infinite r2), never NaN, and fmin is the plain minimum.
      const float full = 0.5f * std::log2(r2[i]);
      lod[i] = full < max_level ? full : max_level;
      cache.rho2[i] = r2[i];
      cache.lod[i] = lod[i];
      cache.valid |= __mmask8(1u << i);
    }
    const __m256 lods = _mm256_and_ps(_mm256_load_ps(lod), minify);  // magnifying lanes: level 0
    if (s.mip == Filter::Nearest) {
      l0 = _mm256_cvttps_epi32(_mm256_floor_ps(_mm256_add_ps(lods, _mm256_set1_ps(0.5f))));
      l1 = l0;
    } else {
      l0 = _mm256_cvttps_epi32(lods);  // size_t(lod), lod >= 0
      f = _mm256_sub_ps(lods, _mm256_cvtepi32_ps(l0));
      const __m256i next = _mm256_add_epi32(l0, _mm256_set1_epi32(1));
      const __m256i has_next = _mm256_cmpgt_epi32(_mm256_set1_epi32(levels), next);
      l1 = select(has_next, next, l0);
      f = _mm256_and_ps(f, _mm256_castsi256_ps(has_next));  // the last level alone
      taps.second = (_mm256_movemask_ps(_mm256_cmp_ps(f, zero, _CMP_GT_OQ)) & active) != 0;
    }
  }
  taps.f = f;
  // Within a level: magnifying lanes filter with mag, minifying ones with min.
  const bool mag_nearest = s.mag == Filter::Nearest, min_nearest = s.min == Filter::Nearest;
  const __m256 nearest = mag_nearest == min_nearest
                             ? (mag_nearest ? _mm256_castsi256_ps(_mm256_set1_epi32(-1)) : zero)
                             : (min_nearest ? minify : _mm256_andnot_ps(minify, _mm256_castsi256_ps(_mm256_set1_epi32(-1))));
  const bool any_nearest = (_mm256_movemask_ps(nearest) & active) != 0;
  const bool any_linear = (~_mm256_movemask_ps(nearest) & active) != 0;
  const __m256 u = reduce(uv.u, s.wrap_s), v = reduce(uv.v, s.wrap_t);
  const __m512 half = _mm512_set1_ps(0.5f);
  const __m512i one_i = _mm512_set1_epi32(1);
  // Both levels at once, the level's size and offset looked up per lane
  // (the tables hold kSimdLevels = 16 entries: one permute each).
  static_assert(TextureSlot::kSimdLevels == 16);
  const __m512i level = both(l0, l1);
  const __m512i wl = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(slot.level_width));
  const __m512i hl = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(slot.level_height));
  const __m512i ol = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(slot.level_offset));
  const __m512 wf = _mm512_cvtepi32_ps(wl), hf = _mm512_cvtepi32_ps(hl);
  const __m512 u2 = both(u, u), v2 = both(v, v);
  __m512i xa = _mm512_setzero_si512(), xb = xa, ya = xa, yb = xa;
  __m512 ax = _mm512_setzero_ps(), ay = ax;
  if (any_linear) {
    const __m512 fx = _mm512_sub_ps(_mm512_mul_ps(u2, wf), half);
    const __m512 fy = _mm512_sub_ps(_mm512_mul_ps(v2, hf), half);
    const __m512 x0f = _mm512_roundscale_ps(fx, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512 y0f = _mm512_roundscale_ps(fy, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    ax = _mm512_sub_ps(fx, x0f);
    ay = _mm512_sub_ps(fy, y0f);
    const __m512i x0 = _mm512_cvttps_epi32(x0f), y0 = _mm512_cvttps_epi32(y0f);
    xa = wrapIndex(x0, wl, s.wrap_s);
    xb = wrapIndex(_mm512_add_epi32(x0, one_i), wl, s.wrap_s);
    ya = wrapIndex(y0, hl, s.wrap_t);
    yb = wrapIndex(_mm512_add_epi32(y0, one_i), hl, s.wrap_t);
  }
  if (any_nearest) {
    const __m512 xf = _mm512_roundscale_ps(_mm512_mul_ps(u2, wf), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512 yf = _mm512_roundscale_ps(_mm512_mul_ps(v2, hf), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512i xn = wrapIndex(_mm512_cvttps_epi32(xf), wl, s.wrap_s);
    const __m512i yn = wrapIndex(_mm512_cvttps_epi32(yf), hl, s.wrap_t);
    const unsigned lanes = unsigned(_mm256_movemask_ps(nearest));
    const __mmask16 near = __mmask16(lanes | lanes << 8);
    xa = _mm512_mask_mov_epi32(xa, near, xn);
    xb = _mm512_mask_mov_epi32(xb, near, xn);
    ya = _mm512_mask_mov_epi32(ya, near, yn);
    yb = _mm512_mask_mov_epi32(yb, near, yn);
    ax = _mm512_maskz_mov_ps(__mmask16(~near), ax);
    ay = _mm512_maskz_mov_ps(__mmask16(~near), ay);
  }
  // (y w + x) * 4 bytes past the level's offset.
  const __m512i row_a = _mm512_mullo_epi32(ya, wl), row_b = _mm512_mullo_epi32(yb, wl);
  auto at = [&](__m512i row, __m512i x) {
    return _mm512_add_epi32(ol, _mm512_slli_epi32(_mm512_add_epi32(row, x), 2));
  };
  taps.offset[0] = at(row_a, xa);
  taps.offset[1] = at(row_a, xb);
  taps.offset[2] = at(row_b, xa);
  taps.offset[3] = at(row_b, xb);
  taps.ax = ax;
  taps.ay = ay;
  return taps;
}

// Whether two slots read the same texels with the same weights at every
// lane: same level sizes, sampler, texcoord set and transform.
bool sameTaps(const TextureSlot& a, const TextureSlot& b) {
  const Sampler &s = a.sampler, &t = b.sampler;
  if (a.texcoord != b.texcoord || a.transformed != b.transformed ||
      a.texture->levels.size() != b.texture->levels.size() || s.wrap_s != t.wrap_s ||
      s.wrap_t != t.wrap_t || s.mag != t.mag || s.min != t.min || s.mipmaps != t.mipmaps || s.mip != t.mip)
    return false;
  if (a.transformed && __builtin_memcmp(a.m, b.m, sizeof(a.m)) != 0) return false;
  return __builtin_memcmp(a.level_width, b.level_width, sizeof(a.level_width)) == 0 &&
         __builtin_memcmp(a.level_height, b.level_height, sizeof(a.level_height)) == 0;
}

// A slot's texels at its taps, as the gathers return them (RGBA8 each):
// per bilinear tap q, the first level's 8 lanes in the low half and the
// second level's (when taps.second) in the high half, so that one 16-lane
// gather and one 16-lane filter serve both levels.
struct TapTexels {
  __m512i texel[4];
};

// The 16-lane mask of TapTexels: the active lanes in the low half, and in
// the high half when the second level is read.
inline __mmask16 levelLanes(const Taps& taps, __mmask8 active) {
  return __mmask16(active | (taps.second ? unsigned(active) << 8 : 0u));
}

inline __m512 mix(__m512 a, __m512 b, __m512 t) {  // glm::mix: a * (1 - t) + b * t
  return _mm512_add_ps(_mm512_mul_ps(a, _mm512_sub_ps(_mm512_set1_ps(1.0f), t)), _mm512_mul_ps(b, t));
}

// The gathers alone: the resolve issues every slot's before it filters any,
// so their cache misses overlap (filtering each slot right after its own
// gathers left about half the textured time waiting on memory).
void gatherTaps(const TextureSlot& slot, const Taps& taps, __mmask8 active, TapTexels& out) {
  const int* const texels = reinterpret_cast<const int*>(slot.texture->texels.data());
  const __mmask16 lanes = levelLanes(taps, active);
  for (int q = 0; q < 4; ++q)
    out.texel[q] = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), lanes, taps.offset[q], texels, 1);
}

// The slot's linear channels (bit c of channels: channel c wanted) from its
// gathered texels: each level's bilinear blend in its half of one 16-lane
// vector, then the blend of the two levels (the scalar sampler's order).
void filterTexels(const TextureSlot& slot, const Taps& taps, const TapTexels& in, __mmask8 active,
                  unsigned channels, __m256 out[4]) {
  const bool srgb = slot.texture->color_space == ColorSpace::Srgb;
  const __mmask16 lanes = levelLanes(taps, active);
  const __m512i byte = _mm512_set1_epi32(0xff);
  const __m512 inv255 = _mm512_set1_ps(1.0f / 255.0f);
  const __m512 ax = taps.ax, ay = taps.ay;
  // A channel whose codes are 0 at every tap of every lane filters to +0
  // exactly (sRGB and linear 0 decode to +0, and the blends' weights are
  // finite and >= 0): the helmet's emissive texture is mostly black.
  const __m512i any = _mm512_or_si512(_mm512_or_si512(in.texel[0], in.texel[1]),
                                      _mm512_or_si512(in.texel[2], in.texel[3]));
  for (int c = 0; c < 4; ++c) {
    if (!(channels >> c & 1)) continue;
    if (_mm512_mask_test_epi32_mask(lanes, any, _mm512_set1_epi32(int(0xffu << (8 * c)))) == 0) {
      out[c] = _mm256_setzero_ps();
      continue;
    }
    __m512 v[4];
    for (int q = 0; q < 4; ++q) {
      const __m512i code = _mm512_and_si512(_mm512_srli_epi32(in.texel[q], unsigned(8 * c)), byte);
      v[q] = (srgb && c < 3)
                 ? _mm512_mask_i32gather_ps(_mm512_setzero_ps(), lanes, code, kSrgbToLinear.data(), 4)
                 : _mm512_mul_ps(_mm512_cvtepi32_ps(code), inv255);
    }
    // sampleLevel: mix(mix(t00, t10, ax), mix(t01, t11, ax), ay), per level
    const __m512 level = mix(mix(v[0], v[1], ax), mix(v[2], v[3], ax), ay);
    const __m256 first = _mm512_castps512_ps256(level);
    out[c] = taps.second ? mix(first, upper(level), taps.f) : first;
  }
}

}  // namespace

void sampleSlotAvx512(const TextureSlot& slot, int lanes, const float* u, const float* v,
                      const float* dudx, const float* dvdx, const float* dudy, const float* dvdy,
                      float* rgba) {
  alignas(32) float in[6][8] = {};
  for (int i = 0; i < lanes && i < 8; ++i) {
    in[0][i] = u[i];
    in[1][i] = v[i];
    in[2][i] = dudx[i];
    in[3][i] = dvdx[i];
    in[4][i] = dudy[i];
    in[5][i] = dvdy[i];
  }
  const __mmask8 active = __mmask8(lanes >= 8 ? 0xff : (1u << lanes) - 1);
  SlotUv uv{_mm256_load_ps(in[0]), _mm256_load_ps(in[1]), _mm256_load_ps(in[2]),
            _mm256_load_ps(in[3]), _mm256_load_ps(in[4]), _mm256_load_ps(in[5])};
  uv = transformUv(slot, uv);
  LodCache cache;
  const Taps taps = computeTaps(slot, uv, active, cache);
  __m256 out[4];
  TapTexels texels;
  gatherTaps(slot, taps, active, texels);
  filterTexels(slot, taps, texels, active, 0xf, out);
  alignas(32) float result[4][8];
  for (int c = 0; c < 4; ++c) _mm256_store_ps(result[c], out[c]);
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < lanes && i < 8; ++i) rgba[c * 8 + i] = result[c][i];
}

namespace {

// The material of a group's textured lanes, per pixel: texturedSurface
// (resolve.cpp) and mappedCoefficients (surface_coefficients.h) in SIMD.
struct TexturedLanes {
  __m256 ka[3], kd[3], ks[3], ke[3], shininess;
  __m256 n[3];
};

// std::clamp(v, lo, hi): v < lo ? lo : (hi < v ? hi : v).
inline __m256 clampStd(__m256 v, __m256 lo, __m256 hi) {
  return select(_mm256_cmp_ps(v, lo, _CMP_LT_OQ), lo, select(_mm256_cmp_ps(hi, v, _CMP_LT_OQ), hi, v));
}

// Which earlier slot (0-3: base, metal-rough, emissive, normal) each slot
// shares its taps with, or itself; remembered for the last material seen.
struct TapSharing {
  const MaterialTextures* material = nullptr;
  int source[4] = {0, 1, 2, 3};
  void update(const MaterialTextures& t) {
    if (material == &t) return;
    material = &t;
    const TextureSlot* slots[4] = {&t.base_color, &t.metallic_roughness, &t.emissive, &t.normal};
    for (int k = 0; k < 4; ++k) {
      source[k] = k;
      if (!slots[k]->texture) continue;
      for (int j = 0; j < k; ++j) {
        if (slots[j]->texture && source[j] == j && sameTaps(*slots[j], *slots[k])) {
          source[k] = j;
          break;
        }
      }
    }
  }
};

// One texcoord set's uv and derivatives at the group's samples
// (resolve.cpp's uvFootprint).
SlotUv footprint(const GroupEntries& g, int set, __m256 f0, __m256 f1, __m256 f2, __m256 s1x,
                 __m256 s2x, __m256 okx, __m256 s1y, __m256 s2y, __m256 oky) {
  using PR = PrimitiveResolve;
  __m256 uv[3][2];
  for (int v = 0; v < 3; ++v)
    for (int c = 0; c < 2; ++c)
      uv[v][c] = g.f(offsetof(PR, uv) + (size_t(set) * 3 + size_t(v)) * sizeof(Vec2) + size_t(c) * kFloat);
  SlotUv out;
  __m256 at[2], dx[2], dy[2];
  for (int c = 0; c < 2; ++c) {
    // w0 uv0 + w1 uv1 + w2 uv2; e1 = uv1 - uv0, e2 = uv2 - uv0
    at[c] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f0, uv[0][c]), _mm256_mul_ps(f1, uv[1][c])),
                          _mm256_mul_ps(f2, uv[2][c]));
    const __m256 e1 = _mm256_sub_ps(uv[1][c], uv[0][c]), e2 = _mm256_sub_ps(uv[2][c], uv[0][c]);
    dx[c] = _mm256_and_ps(_mm256_add_ps(_mm256_mul_ps(s1x, e1), _mm256_mul_ps(s2x, e2)), okx);
    dy[c] = _mm256_and_ps(_mm256_add_ps(_mm256_mul_ps(s1y, e1), _mm256_mul_ps(s2y, e2)), oky);
  }
  const __m256 sum = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(dx[0], dx[1]), dy[0]), dy[1]);
  const __m256 finite = _mm256_cmp_ps(_mm256_and_ps(sum, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))),
                                      _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ);
  out.u = at[0];
  out.v = at[1];
  out.dudx = _mm256_and_ps(dx[0], finite);
  out.dvdx = _mm256_and_ps(dx[1], finite);
  out.dudy = _mm256_and_ps(dy[0], finite);
  out.dvdy = _mm256_and_ps(dy[1], finite);
  return out;
}

inline __m256 laneMask(__mmask8 m) {
  return _mm256_castsi256_ps(_mm256_cmpgt_epi32(
      _mm256_and_si256(_mm256_set1_epi32(m), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)),
      _mm256_setzero_si256()));
}

// The textured lanes' coefficients and normal: the footprint from the
// plane barycentrics at the sample (b1, b2) and at its right and lower
// neighbours, the material's textures sampled, mapped, normal-mapped.
TexturedLanes shadeTextured(const ResolveSegmentInput& in, const GroupEntries& g, const PrimitiveResolve& first,
                            __mmask8 textured, __m512d a, __m512d b1, __m512d b2, __mmask8 solvable,
                            __m256 f0, __m256 f1, __m256 f2, const __m256 n[3], TapSharing& sharing) {
  using PR = PrimitiveResolve;
  const MaterialTextures& t = *first.textures;
  const Material& m = *first.material;
  sharing.update(t);
  const __m512d zero_d = _mm512_setzero_pd(), one_d = _mm512_set1_pd(1.0);
  const __m512d inf_d = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  const size_t det_v = offsetof(PR, det_v), b1_v = offsetof(PR, b1_v), b2_v = offsetof(PR, b2_v);
  const __m512d dvx = g.d(det_v), dvy = g.d(det_v + kDouble), dvz = g.d(det_v + 2 * kDouble);
  const __m512d b1x_ = g.d(b1_v), b1y_ = g.d(b1_v + kDouble), b1z_ = g.d(b1_v + 2 * kDouble);
  const __m512d b2x_ = g.d(b2_v), b2y_ = g.d(b2_v + kDouble), b2z_ = g.d(b2_v + 2 * kDouble);
  const __m512d rx = _mm512_set1_pd(in.right[0]), ry = _mm512_set1_pd(in.right[1]), rz = _mm512_set1_pd(in.right[2]);
  // planeBarycentrics through row + a' r: (c1, c2) and whether the ray meets the plane.
  auto plane = [&](const double* row, __m512d a_, __m512d& c1, __m512d& c2) {
    const __m512d dx = _mm512_add_pd(_mm512_set1_pd(row[0]), _mm512_mul_pd(a_, rx));
    const __m512d dy = _mm512_add_pd(_mm512_set1_pd(row[1]), _mm512_mul_pd(a_, ry));
    const __m512d dz = _mm512_add_pd(_mm512_set1_pd(row[2]), _mm512_mul_pd(a_, rz));
    const __m512d det = dot3(dx, dy, dz, dvx, dvy, dvz);
    const __mmask8 ok = _mm512_cmp_pd_mask(det, zero_d, _CMP_NEQ_UQ) &
                        _mm512_cmp_pd_mask(_mm512_abs_pd(det), inf_d, _CMP_LT_OQ);
    const __m512d inv = _mm512_div_pd(one_d, det);
    c1 = _mm512_mul_pd(dot3(dx, dy, dz, b1x_, b1y_, b1z_), inv);
    c2 = _mm512_mul_pd(dot3(dx, dy, dz, b2x_, b2y_, b2z_), inv);
    return ok;
  };
  __m512d b1x, b2x, b1y, b2y;
  const __mmask8 okx = solvable & plane(in.row_dir, _mm512_add_pd(a, _mm512_set1_pd(in.da)), b1x, b2x);
  const __mmask8 oky = solvable & plane(in.row_dir_down, a, b1y, b2y);
  const __m256 s1x = _mm512_cvtpd_ps(_mm512_sub_pd(b1x, b1)), s2x = _mm512_cvtpd_ps(_mm512_sub_pd(b2x, b2));
  const __m256 s1y = _mm512_cvtpd_ps(_mm512_sub_pd(b1y, b1)), s2y = _mm512_cvtpd_ps(_mm512_sub_pd(b2y, b2));
  const __m256 okx_f = laneMask(okx), oky_f = laneMask(oky);

  const TextureSlot* const slots[4] = {&t.base_color, &t.metallic_roughness, &t.emissive, &t.normal};
  const unsigned channels[4] = {0x7, 0x6, 0x7, 0x7};  // rgb; g, b; rgb; rgb
  const uint8_t fixed = m.phong_fixed;
  bool wanted[4];
  for (int k = 0; k < 4; ++k) wanted[k] = slots[k]->texture != nullptr;
  if (fixed & kPhongEmission) wanted[2] = false;  // ke stays the material's
  SlotUv sets[2];
  bool have_set[2] = {false, false};
  Taps taps[4];
  TapTexels texels[4];
  LodCache cache;
  __m256 sample[4][4];
  for (int k = 0; k < 4; ++k) {
    if (!wanted[k]) continue;
    const TextureSlot& slot = *slots[k];
    const int set = slot.texcoord;
    if (!have_set[set]) {
      sets[set] = footprint(g, set, f0, f1, f2, s1x, s2x, okx_f, s1y, s2y, oky_f);
      have_set[set] = true;
    }
    const int source = sharing.source[k];
    if (source != k && wanted[source]) {
      taps[k] = taps[source];
    } else {
      taps[k] = computeTaps(slot, transformUv(slot, sets[set]), textured, cache);
    }
    gatherTaps(slot, taps[k], textured, texels[k]);
  }
  for (int k = 0; k < 4; ++k)
    if (wanted[k]) filterTexels(*slots[k], taps[k], texels[k], textured, channels[k], sample[k]);

  // mappedCoefficients
  TexturedLanes out;
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  __m256 base[3];
  for (int c = 0; c < 3; ++c) {
    base[c] = _mm256_set1_ps(m.base_color[c]);
    if (wanted[0]) base[c] = _mm256_mul_ps(base[c], sample[0][c]);
  }
  __m256 metallic = _mm256_set1_ps(m.metallic), roughness = _mm256_set1_ps(m.roughness);
  if (wanted[1]) {
    roughness = _mm256_mul_ps(roughness, sample[1][1]);
    metallic = _mm256_mul_ps(metallic, sample[1][2]);
  }
  // mapMetallicRoughness
  const __m256 mc = clampStd(metallic, zero, one), rc = clampStd(roughness, zero, one);
  const __m256 rho4 = _mm256_mul_ps(_mm256_mul_ps(_mm256_mul_ps(rc, rc), rc), rc);
  const __m256 one_minus_m = _mm256_sub_ps(one, mc);
  const __m256 top = _mm256_set1_ps(2048.0f);
  const __m256 shininess =
      select(_mm256_cmp_ps(rho4, zero, _CMP_GT_OQ),
             clampStd(_mm256_sub_ps(_mm256_div_ps(_mm256_set1_ps(2.0f), rho4), _mm256_set1_ps(2.0f)), one, top), top);
  for (int c = 0; c < 3; ++c) {
    const __m256 kd = _mm256_mul_ps(base[c], one_minus_m);
    const __m256 ks = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(0.04f), one_minus_m), _mm256_mul_ps(base[c], mc));
    out.ka[c] = (fixed & kPhongAmbient) ? _mm256_set1_ps(m.ambient[c]) : base[c];
    out.kd[c] = (fixed & kPhongDiffuse) ? _mm256_set1_ps(m.diffuse[c]) : kd;
    out.ks[c] = (fixed & kPhongSpecular) ? _mm256_set1_ps(m.specular[c]) : ks;
    out.ke[c] = _mm256_set1_ps(m.emission[c]);
    if (wanted[2]) out.ke[c] = _mm256_mul_ps(out.ke[c], sample[2][c]);
  }
  out.shininess = (fixed & kPhongShininess) ? _mm256_set1_ps(m.shininess) : shininess;

  for (int c = 0; c < 3; ++c) out.n[c] = n[c];
  if (!wanted[3]) return out;
  // The normal map (texturedSurface): tangent-space xy scaled, the
  // interpolated tangent made orthogonal to n, the perturbed normal unit.
  const __m256 scale = _mm256_set1_ps(m.normal_scale);
  __m256 tn[3];
  for (int c = 0; c < 3; ++c)
    tn[c] = _mm256_sub_ps(_mm256_mul_ps(sample[3][c], _mm256_set1_ps(2.0f)), one);
  tn[0] = _mm256_mul_ps(tn[0], scale);
  tn[1] = _mm256_mul_ps(tn[1], scale);
  __m256 tw[4];
  for (int c = 0; c < 4; ++c) {
    const size_t at = offsetof(PR, tangent) + size_t(c) * kFloat;
    tw[c] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f0, g.f(at)), _mm256_mul_ps(f1, g.f(at + sizeof(Vec4)))),
                          _mm256_mul_ps(f2, g.f(at + 2 * sizeof(Vec4))));
  }
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 d = dot3(n[0], n[1], n[2], tw[0], tw[1], tw[2]);
  __m256 tangent[3];
  for (int c = 0; c < 3; ++c) tangent[c] = _mm256_sub_ps(tw[c], _mm256_mul_ps(n[c], d));
  const __m256 len = _mm256_sqrt_ps(dot3(tangent[0], tangent[1], tangent[2], tangent[0], tangent[1], tangent[2]));
  const __m256 ok_t = _mm256_and_ps(_mm256_cmp_ps(len, _mm256_set1_ps(1e-12f), _CMP_GT_OQ),
                                    _mm256_cmp_ps(len, inf, _CMP_LT_OQ));
  for (int c = 0; c < 3; ++c) tangent[c] = _mm256_div_ps(tangent[c], len);
  const __m256 sign = select(_mm256_cmp_ps(tw[3], zero, _CMP_LT_OQ), _mm256_set1_ps(-1.0f), one);
  // cross(n, tangent) * sign
  const __m256 bt[3] = {
      _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(n[1], tangent[2]), _mm256_mul_ps(tangent[1], n[2])), sign),
      _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(n[2], tangent[0]), _mm256_mul_ps(tangent[2], n[0])), sign),
      _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(n[0], tangent[1]), _mm256_mul_ps(tangent[0], n[1])), sign)};
  __m256 p[3];
  for (int c = 0; c < 3; ++c)
    p[c] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(tangent[c], tn[0]), _mm256_mul_ps(bt[c], tn[1])),
                         _mm256_mul_ps(n[c], tn[2]));
  const __m256 plen = _mm256_sqrt_ps(dot3(p[0], p[1], p[2], p[0], p[1], p[2]));
  const __m256 ok = _mm256_and_ps(ok_t, _mm256_and_ps(_mm256_cmp_ps(plen, zero, _CMP_GT_OQ),
                                                     _mm256_cmp_ps(plen, inf, _CMP_LT_OQ)));
  for (int c = 0; c < 3; ++c) out.n[c] = select(ok, _mm256_div_ps(p[c], plen), n[c]);
  return out;
}

}  // namespace

void indexRowAvx512(const uint32_t* row, int w, PrimitiveTable& table, int32_t* out) {
  // The previous 16 pixels (before the row: none shown), and the entry of the last.
  __m512i carry = _mm512_set1_epi32(int32_t(kNoPrimitive));
  int32_t last_entry = -1;
  alignas(64) uint32_t vis[16];
  for (int x = 0; x < w; x += 16) {
    const int n = std::min(16, w - x);
    const __mmask16 valid = n == 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1);
    const __m512i v = _mm512_maskz_loadu_epi32(valid, row + x);
    // Each pixel's left neighbour: [carry[15], v[0], ..., v[14]].
    const __m512i left = _mm512_alignr_epi32(v, carry, 15);
    __mmask16 change = _mm512_mask_cmpneq_epi32_mask(valid, v, left);
    __m512i entries = _mm512_set1_epi32(last_entry);
    if (change != 0) {
      _mm512_store_si512(vis, v);
      do {  // each run from its first pixel on
        const int i = __builtin_ctz(change);
        last_entry = isCovered(vis[i]) ? table.entryOf(vis[i]) : -1;
        entries = _mm512_mask_mov_epi32(entries, __mmask16(0xFFFFu << i), _mm512_set1_epi32(last_entry));
        change &= __mmask16(change - 1);
      } while (change != 0);
    }
    _mm512_mask_storeu_epi32(out + x, valid, entries);
    carry = v;
  }
}

uint64_t resolveSegmentAvx512(const ResolveSegmentInput& in, float* stage) {
  using PR = PrimitiveResolve;
  const __m512d one = _mm512_set1_pd(1.0), zero_d = _mm512_setzero_pd();
  const __m512d third = _mm512_set1_pd(1.0 / 3.0);  // DVec3 bary(1.0 / 3.0)
  const __m512d inf_d = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  const __m256 zero_f = _mm256_setzero_ps();
  const __m256 inf_f = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 sign_f = _mm256_set1_ps(-0.0f);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512d rdx = _mm512_set1_pd(in.row_dir[0]), rdy = _mm512_set1_pd(in.row_dir[1]),
                rdz = _mm512_set1_pd(in.row_dir[2]);
  const __m512d rx = _mm512_set1_pd(in.right[0]), ry = _mm512_set1_pd(in.right[1]),
                rz = _mm512_set1_pd(in.right[2]);
  const __m256 ex = _mm256_set1_ps(in.eye[0]), ey = _mm256_set1_ps(in.eye[1]),
               ez = _mm256_set1_ps(in.eye[2]);
  const __m256 fx = _mm256_set1_ps(in.forward[0]), fy = _mm256_set1_ps(in.forward[1]),
               fz = _mm256_set1_ps(in.forward[2]);
  const char* const base = reinterpret_cast<const char*>(in.entries);
  const int planes = in.gouraud ? kResolveKernelPlanes + 3 : kResolveKernelPlanes;
  uint64_t redo = 0;
  TapSharing sharing;

  const __m256i entry_bytes = _mm256_set1_epi32(int32_t(sizeof(PR)));
  for (int i = 0; i < in.count; i += 8) {
    // Masked loads: the lanes past the segment's end read nothing.
    const __mmask8 lanes = __mmask8(in.count - i >= 8 ? 0xFF : (1u << (in.count - i)) - 1);
    const __m256i entry =
        _mm512_castsi512_si256(_mm512_maskz_loadu_epi32(__mmask16(lanes), in.entry + i));
    const __m256i in_range = _mm256_cmpgt_epi32(_mm256_set1_epi32(in.count - i), lane);
    const __m256i covered_i =
        _mm256_and_si256(in_range, _mm256_cmpgt_epi32(entry, _mm256_set1_epi32(-1)));
    // The entries' byte offsets (covered lanes; the others compare with none).
    const __m256i offset = _mm256_mullo_epi32(entry, entry_bytes);
    const __m256 covered_f = _mm256_castsi256_ps(covered_i);
    const __mmask8 covered = __mmask8(_mm256_movemask_ps(covered_f));
    float* const out = stage + i;
    if (covered == 0) {  // nothing here: the empty values
      _mm256_storeu_ps(out, inf_f);
      for (int k = 1; k < planes; ++k) _mm256_storeu_ps(out + k * kResolveSegment, zero_f);
      continue;
    }
    // The group's distinct primitives, first lane first.
    GroupEntries g;
    __mmask8 left = covered;
    while (left != 0 && g.count < kMaxEntries) {
      const int32_t at = in.entry[i + __builtin_ctz(left)] * int32_t(sizeof(PR));
      const __m256 same =
          _mm256_castsi256_ps(_mm256_and_si256(covered_i, _mm256_cmpeq_epi32(offset, _mm256_set1_epi32(at))));
      g.entry[g.count] = base + at;
      g.lanes[g.count] = __mmask8(_mm256_movemask_ps(same));
      g.lane_mask[g.count] = same;
      left &= __mmask8(~g.lanes[g.count]);
      ++g.count;
    }
    if (left != 0) {
      redo |= uint64_t(covered) << i;
      _mm256_storeu_ps(out, inf_f);  // the uncovered lanes' empty values
      for (int k = 1; k < planes; ++k) _mm256_storeu_ps(out + k * kResolveSegment, zero_f);
      continue;
    }

    const __m512d a = _mm512_maskz_loadu_pd(lanes, in.a + i);
    // d = row_dir + a * r
    const __m512d dx = _mm512_add_pd(rdx, _mm512_mul_pd(a, rx));
    const __m512d dy = _mm512_add_pd(rdy, _mm512_mul_pd(a, ry));
    const __m512d dz = _mm512_add_pd(rdz, _mm512_mul_pd(a, rz));
    // det = dot(d, det_v); solvable where det != 0 and finite
    const size_t det_v = offsetof(PR, det_v), b1_v = offsetof(PR, b1_v), b2_v = offsetof(PR, b2_v);
    const __m512d det = dot3(dx, dy, dz, g.d(det_v), g.d(det_v + kDouble), g.d(det_v + 2 * kDouble));
    const __mmask8 solvable =
        covered & _mm512_cmp_pd_mask(det, zero_d, _CMP_NEQ_UQ) &
        _mm512_cmp_pd_mask(_mm512_abs_pd(det), inf_d, _CMP_LT_OQ);
    const __m512d inv = _mm512_div_pd(one, det);
    const __m512d b1 = _mm512_mul_pd(
        dot3(dx, dy, dz, g.d(b1_v), g.d(b1_v + kDouble), g.d(b1_v + 2 * kDouble)), inv);
    const __m512d b2 = _mm512_mul_pd(
        dot3(dx, dy, dz, g.d(b2_v), g.d(b2_v + kDouble), g.d(b2_v + 2 * kDouble)), inv);
    // clampBarycentrics: b0 = 1.0 - b1 - b2; outside the triangle, clamp to
    // >= 0 (std::max(b, 0.0) = b < 0 ? 0 : b) and divide by the sum if it is > 0.
    const __m512d b0 = _mm512_sub_pd(_mm512_sub_pd(one, b1), b2);
    const __mmask8 neg0 = _mm512_cmp_pd_mask(b0, zero_d, _CMP_LT_OQ);
    const __mmask8 neg1 = _mm512_cmp_pd_mask(b1, zero_d, _CMP_LT_OQ);
    const __mmask8 neg2 = _mm512_cmp_pd_mask(b2, zero_d, _CMP_LT_OQ);
    const __mmask8 outside = neg0 | neg1 | neg2;
    const __m512d c0 = _mm512_mask_mov_pd(b0, neg0, zero_d);
    const __m512d c1 = _mm512_mask_mov_pd(b1, neg1, zero_d);
    const __m512d c2 = _mm512_mask_mov_pd(b2, neg2, zero_d);
    const __m512d sum = _mm512_add_pd(_mm512_add_pd(c0, c1), c2);
    const __mmask8 renormalized = solvable & outside & _mm512_cmp_pd_mask(sum, zero_d, _CMP_GT_OQ);
    const __mmask8 inside = solvable & __mmask8(~outside);
    __m512d w0 = third, w1 = third, w2 = third;
    w0 = _mm512_mask_mov_pd(w0, inside, b0);
    w1 = _mm512_mask_mov_pd(w1, inside, b1);
    w2 = _mm512_mask_mov_pd(w2, inside, b2);
    if (renormalized != 0) {  // rare: three divisions saved in most groups
      w0 = _mm512_mask_div_pd(w0, renormalized, c0, sum);
      w1 = _mm512_mask_div_pd(w1, renormalized, c1, sum);
      w2 = _mm512_mask_div_pd(w2, renormalized, c2, sum);
    }

    // pos = Vec3(bary.x * p0 + bary.y * p1 + bary.z * p2)
    __m256 pos[3];
    for (int k = 0; k < 3; ++k) {
      const size_t c = size_t(k) * kDouble;
      const __m512d p = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(w0, g.d(offsetof(PR, p0) + c)),
                        _mm512_mul_pd(w1, g.d(offsetof(PR, p1) + c))),
          _mm512_mul_pd(w2, g.d(offsetof(PR, p2) + c)));
      pos[k] = _mm512_cvtpd_ps(p);
    }
    // n = float(bary.x) * n0 + float(bary.y) * n1 + float(bary.z) * n2, then n / |n|
    const __m256 f0 = _mm512_cvtpd_ps(w0), f1 = _mm512_cvtpd_ps(w1), f2 = _mm512_cvtpd_ps(w2);
    __m256 n[3];
    for (int k = 0; k < 3; ++k) {
      const size_t c = size_t(k) * kFloat;
      n[k] = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f0, g.f(offsetof(PR, n0) + c)),
                                         _mm256_mul_ps(f1, g.f(offsetof(PR, n1) + c))),
                           _mm256_mul_ps(f2, g.f(offsetof(PR, n2) + c)));
    }
    const __m256 len = _mm256_sqrt_ps(dot3(n[0], n[1], n[2], n[0], n[1], n[2]));
    const __m256 unit = _mm256_and_ps(_mm256_cmp_ps(len, zero_f, _CMP_GT_OQ),
                                      _mm256_cmp_ps(len, inf_f, _CMP_LT_OQ));
    const __m256 inv_len = _mm256_div_ps(_mm256_set1_ps(1.0f), len);  // n *= 1.0f / len
    for (int k = 0; k < 3; ++k) n[k] = _mm256_blendv_ps(n[k], _mm256_mul_ps(n[k], inv_len), unit);
    // The face-normal fallback is the scalar code's.
    const __mmask8 fallback = covered & __mmask8(~_mm256_movemask_ps(unit));
    redo |= uint64_t(fallback) << i;
    // Textured lanes (PrimitiveResolve::simd_textured) of the group's first
    // textured material here; others of a second material go back.
    __mmask8 textured = 0;
    const PR* textured_entry = nullptr;
    for (int j = 0; j < g.count; ++j) {
      const PR& e = *reinterpret_cast<const PR*>(g.entry[j]);
      if (!e.simd_textured) {
        if (e.shaded) redo |= uint64_t(g.lanes[j]) << i;  // vertex colours, or beyond the sampler
        continue;
      }
      if (!textured_entry) textured_entry = &e;
      if (e.textures == textured_entry->textures) {
        textured |= g.lanes[j];
      } else {
        redo |= uint64_t(g.lanes[j]) << i;
      }
    }
    textured &= __mmask8(~fallback);
    TexturedLanes surface;
    __m256 textured_f = zero_f;
    if (textured != 0) {
      surface = shadeTextured(in, g, *textured_entry, textured, a, b1, b2, solvable, f0, f1, f2, n, sharing);
      textured_f = laneMask(textured);
      for (int k = 0; k < 3; ++k) n[k] = _mm256_blendv_ps(n[k], surface.n[k], textured_f);
    }
    // Back faces: n = -n (two-sided lighting), in the lanes of each entry
    // whose visibility carries the back-face bit.
    __m256 back = zero_f;
    for (int j = 0; j < g.count; ++j) {
      const uint32_t visibility =
          *reinterpret_cast<const uint32_t*>(g.entry[j] + offsetof(PR, visibility));
      if (visibility & kBackFaceBit) back = _mm256_or_ps(back, g.lane_mask[j]);
    }
    for (int k = 0; k < 3; ++k) n[k] = _mm256_xor_ps(n[k], _mm256_and_ps(back, sign_f));
    // view depth = dot(pos - eye, forward); +inf where uncovered
    const __m256 depth = dot3(_mm256_sub_ps(pos[0], ex), _mm256_sub_ps(pos[1], ey),
                              _mm256_sub_ps(pos[2], ez), fx, fy, fz);

    _mm256_storeu_ps(out + 0 * kResolveSegment, _mm256_blendv_ps(inf_f, depth, covered_f));
    for (int k = 0; k < 3; ++k) {
      _mm256_storeu_ps(out + (1 + k) * kResolveSegment, _mm256_and_ps(pos[k], covered_f));
      _mm256_storeu_ps(out + (4 + k) * kResolveSegment, _mm256_and_ps(n[k], covered_f));
    }
    // ka, kd, ks, ke, shininess: the material's (PrimitiveResolve::coefficients),
    // one broadcast where every entry of the group has the same material.
    bool one_material = true;
    for (int j = 1; in.coefficients && j < g.count; ++j) {
      one_material = one_material && *reinterpret_cast<const Material* const*>(g.entry[j] + offsetof(PR, material)) ==
                                         *reinterpret_cast<const Material* const*>(g.entry[0] + offsetof(PR, material));
    }
    const float* const first_coefficients = reinterpret_cast<const float*>(g.entry[0] + offsetof(PR, coefficients));
    for (int k = 0; in.coefficients && k < 13; ++k) {
      __m256 c = one_material ? _mm256_set1_ps(first_coefficients[k])
                              : g.f(offsetof(PR, coefficients) + size_t(k) * kFloat);
      if (textured != 0) {
        const __m256 mapped = k < 3 ? surface.ka[k] : k < 6 ? surface.kd[k - 3] : k < 9 ? surface.ks[k - 6]
                              : k < 12 ? surface.ke[k - 9] : surface.shininess;
        c = _mm256_blendv_ps(c, mapped, textured_f);
      }
      _mm256_storeu_ps(out + (7 + k) * kResolveSegment, _mm256_and_ps(c, covered_f));
    }
    if (in.gouraud) {
      // float(bary.x) * c0 + float(bary.y) * c1 + float(bary.z) * c2
      for (int k = 0; k < 3; ++k) {
        const size_t c = size_t(k) * kFloat;
        const __m256 colour =
            _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f0, g.f(offsetof(PR, c0) + c)),
                                        _mm256_mul_ps(f1, g.f(offsetof(PR, c1) + c))),
                          _mm256_mul_ps(f2, g.f(offsetof(PR, c2) + c)));
        _mm256_storeu_ps(out + (kResolveKernelPlanes + k) * kResolveSegment,
                         _mm256_and_ps(colour, covered_f));
      }
    }
  }
  return redo;
}

}  // namespace tessera::raster
