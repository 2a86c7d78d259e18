// Binning one light into the tiles of its screen bound, once for every
// instruction set: each of cull_kernels_{scalar,avx2,avx512}.cpp defines
// TESSERA_KERNEL_NS and V, then includes this file. See
// lighting/cull_kernels.h for the contract and lighting/cull.h for the
// culling it serves.
//
// A row of the bound's tiles is one vector of lanes (tiles are stored as
// arrays, TileBoundsView): the depth test and the slice test run on all of
// them at once, and the tiles that pass are packed into the output with a
// compress store. No branch depends on a test's outcome, which no predictor
// could guess. Every test gives exactly the scalar answer of
// TileDepthBounds (empty, the range test, sliceMask), lane by lane.

namespace tessera::TESSERA_KERNEL_NS {

namespace {
#include "lighting/slice_of_simd.h"

template <bool kClusters>
size_t binLightImpl(const TileBoundsView& b, const LightRect& r, uint32_t light, uint32_t* tiles,
                    uint32_t* lights, uint32_t* per_tile) {
  using F = typename V::F;
  using I = typename V::I;
  const F lo = V::set1(r.lo), hi = V::set1(r.hi);
  const I light_v = V::set1I(int32_t(light)), one = V::set1I(1), all = V::set1I(-1);
  const I last_slice = V::set1I(kDepthSlices - 1);
  size_t kept = 0;
  for (int ty = r.ty0; ty <= r.ty1; ++ty) {
    const int row = ty * b.tiles_x;
    for (int tx = r.tx0; tx <= r.tx1; tx += V::kWidth) {
      const int t = row + tx;
      const uint32_t lanes = simd::leadingLanes<V>(r.tx1 + 1 - tx);
      const F z_min = V::loadMasked(b.z_min + t, lanes), z_max = V::loadMasked(b.z_max + t, lanes);
      // Failing needs a definite comparison: a NaN bound is kept (conservative).
      const auto fails = V::orM(V::orM(V::gt(z_min, z_max), V::lt(hi, z_min)), V::gt(lo, z_max));
      uint32_t pass = lanes & ~V::maskBits(fails);
      if constexpr (kClusters) {
        // The slices a..b the interval meets (all for a degenerate range),
        // against the slices the tile's surfaces occupy.
        const F scale = V::loadMasked(b.slice_scale + t, lanes);
        const I a = sliceOfV<V>(z_min, scale, V::max(lo, z_min));
        const I c = sliceOfV<V>(z_min, scale, V::min(hi, z_max));
        const I meets = V::andI(V::srlv(all, V::subI(last_slice, c)), V::sllv(all, a));
        const I slices = V::selectI(V::gt(z_max, z_min), meets, all);
        const I occupied = V::loadMaskedI(b.slice_mask + t, lanes);
        pass &= V::maskBits(V::nonZeroI(V::andI(slices, occupied)));
      }
      const int n = V::compressStoreI(tiles + kept, pass, V::addI(V::set1I(t), V::laneIndex()));
      V::compressStoreI(lights + kept, pass, light_v);
      kept += size_t(n);
      V::storeMaskedI(per_tile + t, pass, V::addI(V::loadMaskedI(per_tile + t, pass), one));
    }
  }
  return kept;
}

}  // namespace

size_t binLight(const TileBoundsView& bounds, const LightRect& rect, uint32_t light,
                uint32_t* tiles, uint32_t* lights, uint32_t* per_tile) {
  return binLightImpl<false>(bounds, rect, light, tiles, lights, per_tile);
}

size_t binLightClusters(const TileBoundsView& bounds, const LightRect& rect, uint32_t light,
                        uint32_t* tiles, uint32_t* lights, uint32_t* per_tile) {
  return binLightImpl<true>(bounds, rect, light, tiles, lights, per_tile);
}

}  // namespace tessera::TESSERA_KERNEL_NS
