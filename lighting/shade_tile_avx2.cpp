// The lighting kernel compiled for Avx2 (flags set on this file only, in
// lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/shade_tile.h"

#define TESSERA_KERNEL_NS kernel_avx2
namespace tessera::kernel_avx2 { using V = simd::Avx2; }
#include "lighting/shade_tile_kernel.inc"
