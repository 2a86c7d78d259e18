// The tile walk compiled for Scalar (flags set on this file only, in
// gbuffer/CMakeLists.txt).
#include <cstddef>
#include <cstdint>

#include "core/simd.h"
#include "gbuffer/limits.h"
#include "gbuffer/raster_kernel.h"
#include "gbuffer/raster_tile.h"

#define TESSERA_RASTER_NS raster_scalar
namespace tessera::raster::raster_scalar { using V = simd::Scalar; }
#include "gbuffer/raster_tile_kernel.inc"
