// The tile depth bounds' column passes compiled for Avx512 (flags set on this
// file only, in lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/tile_bounds.h"

#define TESSERA_KERNEL_NS bounds_avx512
namespace tessera::bounds_avx512 { using V = simd::Avx512; }
#include "lighting/tile_bounds_kernel.inc"
