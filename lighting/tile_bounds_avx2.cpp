// The tile depth bounds' column passes compiled for Avx2 (flags set on this
// file only, in lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/tile_bounds.h"

#define TESSERA_KERNEL_NS bounds_avx2
namespace tessera::bounds_avx2 { using V = simd::Avx2; }
#include "lighting/tile_bounds_kernel.inc"
