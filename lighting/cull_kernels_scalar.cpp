// The culling kernels (tile depth bounds, light rects, light binning) for
// Scalar (flags set on this file only, in lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/cull_kernels.h"
#include "lighting/tile_bounds.h"

#define TESSERA_KERNEL_NS cull_scalar
namespace tessera::cull_scalar { using V = simd::Scalar; }
#include "lighting/tile_bounds_kernel.inc"
#include "lighting/light_rects_kernel.inc"
#include "lighting/light_bins_kernel.inc"
