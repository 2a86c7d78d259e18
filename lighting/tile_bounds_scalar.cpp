// The tile depth bounds' column passes compiled for Scalar (flags set on this
// file only, in lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/tile_bounds.h"

#define TESSERA_KERNEL_NS bounds_scalar
namespace tessera::bounds_scalar { using V = simd::Scalar; }
#include "lighting/tile_bounds_kernel.inc"
