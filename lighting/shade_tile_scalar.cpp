// The lighting kernel compiled for Scalar (flags set on this file only, in
// lighting/CMakeLists.txt).
#include "core/simd.h"
#include "lighting/shade_tile.h"

#define TESSERA_KERNEL_NS kernel_scalar
namespace tessera::kernel_scalar { using V = simd::Scalar; }
#include "lighting/shade_tile_kernel.inc"
