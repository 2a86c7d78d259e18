// The per-pixel and per-tile loops of light culling, compiled once per
// instruction set (lighting/cull_kernels_{scalar,avx2,avx512}.cpp):
//
//   depthColumns, sliceColumns   lighting/tile_bounds_kernel.inc, for
//                                computeTileDepthBounds (tile_bounds.h)
//   lightRects                   lighting/light_rects_kernel.inc, and
//   binLight<kClusters>          lighting/light_bins_kernel.inc, for
//                                buildTileLightLists (cull.h)
//
// Plain data and declarations only: this header is seen by code compiled
// with wider instructions than the rest of the library.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lighting/kernel_isa.h"

namespace tessera {

// The tile depth bounds as arrays (tile t = ty * tiles_x + tx), so that a
// row of tiles is one vector load per field.
struct TileBoundsView {
  const float* z_min;
  const float* z_max;
  const float* slice_scale;
  const uint32_t* slice_mask;
  int tiles_x;
};

// A light's candidate tiles, [tx0, tx1] x [ty0, ty1], and its view-depth
// interval [lo, hi].
struct LightRect {
  int tx0, ty0, tx1, ty1;
  float lo, hi;
};

// What lightRects needs of the camera and the tile grid.
struct RectCamera {
  float view[3][4];       // rows of world_to_view: view x, y, z of a world point
  float width, height;    // the camera's image, pixels
  float last_x, last_y;   // the last pixel of the tile grid's image (rects are clamped to it)
  float x_scale, y_scale;  // pixels per unit of image-plane tangent (perspective)
                           // or of view-space distance (orthographic)
  float tile;             // lighting tile size in pixels
  bool orthographic;
};

// Light bounding spheres, world space, a batch at a time. Distant lights
// have an infinite radius.
inline constexpr int kRectBatch = 16;
struct alignas(64) LightSpheres {
  alignas(64) float x[kRectBatch], y[kRectBatch], z[kRectBatch], radius[kRectBatch];
};
struct alignas(64) LightRects {
  alignas(64) int32_t tx0[kRectBatch], ty0[kRectBatch], tx1[kRectBatch], ty1[kRectBatch];
  alignas(64) float lo[kRectBatch], hi[kRectBatch];
  uint32_t visible;  // bit k: sphere k can be seen (its rect is in the image)
};

// Room past the kept tiles that binLight may write (a whole vector's worth).
inline constexpr size_t kBinSlack = 16;

// One instruction set's culling kernels; each kernel translation unit
// defines the functions in its own namespace (cull_scalar, cull_avx2,
// cull_avx512).
struct CullKernels {
  // lo[x], hi[x] = min / max of lo[x], hi[x] and the covered depths of
  // column x over `rows` rows (stride apart) of width pixels.
  void (*depth_columns)(const float* depth, const uint32_t* visibility, size_t stride,
                        int width, int rows, uint32_t no_primitive, float* lo, float* hi);
  // mask[x] |= the slice bit (z_min[x], scale[x]) of each covered pixel of
  // column x.
  void (*slice_columns)(const float* depth, const uint32_t* visibility, size_t stride,
                        int width, int rows, uint32_t no_primitive, const float* z_min,
                        const float* scale, uint32_t* mask);
  // The LightRect of each of the kRectBatch spheres (see
  // lighting/light_rects_kernel.inc), every ISA giving the same bits.
  void (*light_rects)(const RectCamera& camera, const LightSpheres& spheres, LightRects& rects);
  // Appends (tile, light) to tiles[] / lights[] for every tile of the rect
  // whose bounds the light's interval meets (and, for bin_light_clusters,
  // whose occupied slices it meets), in tile order, and counts them in
  // per_tile[t]; returns how many. tiles[] and lights[] need room for every
  // tile of the rect plus kBinSlack.
  size_t (*bin_light)(const TileBoundsView& bounds, const LightRect& rect, uint32_t light,
                      uint32_t* tiles, uint32_t* lights, uint32_t* per_tile);
  size_t (*bin_light_clusters)(const TileBoundsView& bounds, const LightRect& rect,
                               uint32_t light, uint32_t* tiles, uint32_t* lights,
                               uint32_t* per_tile);
};

// The kernels of `isa`; the scalar ones where this build lacks it.
const CullKernels& cullKernels(KernelIsa isa);

}  // namespace tessera
