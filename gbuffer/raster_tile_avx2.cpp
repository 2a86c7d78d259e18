// The tile walk compiled for Avx2 (flags set on this file only, in
// gbuffer/CMakeLists.txt).
#include <cstddef>
#include <cstdint>

#include "core/simd.h"
#include "gbuffer/limits.h"
#include "gbuffer/raster_kernel.h"
#include "gbuffer/raster_tile.h"

#define TESSERA_RASTER_NS raster_avx2
namespace tessera::raster::raster_avx2 { using V = simd::Avx2; }
#include "gbuffer/raster_tile_kernel.inc"
