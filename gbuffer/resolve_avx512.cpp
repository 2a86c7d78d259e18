// The resolve kernel for AVX-512 (flags on this file only, in
// gbuffer/CMakeLists.txt). Every expression mirrors one in resolveTile's
// scalar loop (gbuffer/resolve.cpp); the comments name it.
#include <immintrin.h>

#include <cstddef>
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

// The primitive entries of a group of 8 pixels, at most kMaxEntries of
// them: each field is a broadcast of the first entry's value, then each
// further entry's value blended into its lanes. Per lane that is exactly
// the value the scalar path reads, and for the 1-3 primitives a group of
// small triangles shows it is far cheaper than gathers (measured slower
// than the scalar code) or the scalar path itself.
constexpr int kMaxEntries = 4;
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

}  // namespace

uint64_t resolveSegmentAvx512(const ResolveSegmentInput& in, float* stage) {
  using PR = PrimitiveResolve;
  const __m512d one = _mm512_set1_pd(1.0), zero_d = _mm512_setzero_pd();
  const __m512d third = _mm512_set1_pd(1.0 / 3.0);  // DVec3 bary(1.0 / 3.0)
  const __m512d inf_d = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  const __m256 zero_f = _mm256_setzero_ps();
  const __m256 inf_f = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 sign_f = _mm256_set1_ps(-0.0f);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512d width = _mm512_set1_pd(double(in.width)), half_width = _mm512_set1_pd(in.half_width);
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

  for (int i = 0; i < in.count; i += 8) {
    const __m256i offset = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.offset + i));
    const __m256i in_range = _mm256_cmpgt_epi32(_mm256_set1_epi32(in.count - i), lane);
    const __m256i covered_i =
        _mm256_and_si256(in_range, _mm256_cmpgt_epi32(offset, _mm256_set1_epi32(-1)));
    const __m256 covered_f = _mm256_castsi256_ps(covered_i);
    const __mmask8 covered = __mmask8(_mm256_movemask_ps(covered_f));
    float* const out = stage + i;
    if (covered == 0) {  // nothing here: the empty values
      _mm256_storeu_ps(out, inf_f);
      for (int k = 1; k < planes; ++k) _mm256_storeu_ps(out + k * kResolveSegment, zero_f);
      continue;
    }
    // The group's distinct primitives, first lane first; more than
    // kMaxEntries go back to the scalar path.
    GroupEntries g;
    __mmask8 left = covered;
    while (left != 0 && g.count < kMaxEntries) {
      const int32_t at = in.offset[i + __builtin_ctz(left)];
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

    // ndc_x = 2.0 * (x + 0.5) / width - 1.0; a = ndc_x * half_width
    const __m512d x = _mm512_cvtepi32_pd(_mm256_add_epi32(_mm256_set1_epi32(in.x0 + i), lane));
    const __m512d ndc_x = _mm512_sub_pd(
        _mm512_div_pd(_mm512_mul_pd(_mm512_set1_pd(2.0), _mm512_add_pd(x, _mm512_set1_pd(0.5))),
                      width),
        one);
    const __m512d a = _mm512_mul_pd(ndc_x, half_width);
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
    w0 = _mm512_mask_div_pd(w0, renormalized, c0, sum);
    w1 = _mm512_mask_div_pd(w1, renormalized, c1, sum);
    w2 = _mm512_mask_div_pd(w2, renormalized, c2, sum);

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
    redo |= uint64_t(covered & __mmask8(~_mm256_movemask_ps(unit))) << i;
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
    // ka, kd, ks, ke, shininess: the material's (PrimitiveResolve::coefficients).
    for (int k = 0; k < 13; ++k) {
      _mm256_storeu_ps(out + (7 + k) * kResolveSegment,
                       _mm256_and_ps(g.f(offsetof(PR, coefficients) + size_t(k) * kFloat), covered_f));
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
