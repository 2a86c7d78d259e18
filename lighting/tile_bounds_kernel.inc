// The tile depth bounds' per-pixel work, once for every instruction set:
// each of cull_kernels_{scalar,avx2,avx512}.cpp defines TESSERA_KERNEL_NS and
// V, then includes this file. See lighting/tile_bounds.h.
//
// The work runs down the columns of one strip of tile rows: every pixel of
// a row is one lane, so any tile size and image width vectorise the same
// way, and the per-tile reduction is left to the caller (one pass over the
// strip's columns). Both functions compute exactly what the reference
// (computeTileDepthBoundsReference) computes pixel by pixel: min, max and
// the slice index are exact in any order (but for which of -0 and +0 a
// range starts at, which compare equal).

namespace tessera::TESSERA_KERNEL_NS {

namespace {
#include "lighting/slice_of_simd.h"
}  // namespace

void depthColumns(const float* depth, const uint32_t* visibility, size_t stride, int width,
                  int rows, uint32_t no_primitive, float* lo, float* hi) {
  using F = typename V::F;
  using I = typename V::I;
  const F inf = V::set1(INFINITY), minus_inf = V::set1(-INFINITY);
  const I none = V::set1I(int32_t(no_primitive));
  for (int y = 0; y < rows; ++y) {
    const float* const z = depth + size_t(y) * stride;
    const uint32_t* const vis = visibility + size_t(y) * stride;
    for (int x = 0; x < width; x += V::kWidth) {
      const uint32_t bits = simd::leadingLanes<V>(width - x);
      const F zv = V::loadMasked(z + x, bits);
      const auto empty = V::eqI(V::loadMaskedI(vis + x, bits), none);
      // min(value, acc) keeps acc when value is NaN, as std::min(acc, value).
      V::store(lo + x, V::min(V::select(empty, inf, zv), V::load(lo + x)));
      V::store(hi + x, V::max(V::select(empty, minus_inf, zv), V::load(hi + x)));
    }
  }
}

void sliceColumns(const float* depth, const uint32_t* visibility, size_t stride, int width,
                  int rows, uint32_t no_primitive, const float* z_min, const float* scale,
                  uint32_t* mask) {
  using F = typename V::F;
  using I = typename V::I;
  const I none = V::set1I(int32_t(no_primitive)), one = V::set1I(1), no_bits = V::set1I(0);
  for (int y = 0; y < rows; ++y) {
    const float* const z = depth + size_t(y) * stride;
    const uint32_t* const vis = visibility + size_t(y) * stride;
    for (int x = 0; x < width; x += V::kWidth) {
      const uint32_t bits = simd::leadingLanes<V>(width - x);
      const F zv = V::loadMasked(z + x, bits);
      const auto empty = V::eqI(V::loadMaskedI(vis + x, bits), none);
      const I slice = sliceOfV<V>(V::load(z_min + x), V::load(scale + x), zv);
      const I bit = V::selectI(empty, no_bits, V::sllv(one, slice));
      V::storeI(mask + x, V::orI(V::loadI(mask + x), bit));
    }
  }
}

}  // namespace tessera::TESSERA_KERNEL_NS
