// The culling kernels (tile depth bounds, light rects, light binning) for
// Avx2 (flags set on this file only, in lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/cull_kernels.h"
#include "lighting/tile_bounds.h"

#define TESSERA_KERNEL_NS cull_avx2
namespace tessera::cull_avx2 { using V = simd::Avx2; }
#include "lighting/tile_bounds_kernel.inc"
#include "lighting/light_rects_kernel.inc"
#include "lighting/light_bins_kernel.inc"
