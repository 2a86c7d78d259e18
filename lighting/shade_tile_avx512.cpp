// The lighting kernel compiled for Avx512 (flags set on this file only, in
// lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/shade_tile.h"

#define TESSERA_KERNEL_NS kernel_avx512
namespace tessera::kernel_avx512 { using V = simd::Avx512; }
#include "lighting/shade_tile_kernel.inc"
