// TileDepthBounds::sliceOf (lighting/tile_bounds.h) over a core/simd.h
// vocabulary V, giving the same slice in every lane as the scalar function:
// k = (z - z_min) scale, 0 unless k > 0 (NaN included), at most 31,
// truncated.
//
// Included by each kernel translation unit inside its own namespace.
#pragma once

template <class V>
inline typename V::I sliceOfV(typename V::F z_min, typename V::F scale, typename V::F z) {
  const typename V::F k = (z - z_min) * scale;
  const typename V::F zero = V::set1(0.0f);
  return V::toInt(V::select(V::gt(k, zero), V::min(k, V::set1(float(kDepthSlices - 1))), zero));
}
