// The fast tile walk, one kernel source (raster_tile_kernel.inc) compiled
// once per instruction set in its own translation unit, chosen at run time
// by CPU detection (as lighting/shade_tile.h does). Every kernel writes the
// same bits as the per-pixel reference walk in raster_tile.cpp; the tests
// compare them pixel for pixel.
//
// The walk, per triangle and tile: the triangle's pixel bounding box inside
// the tile is cut into blocks of kBlock x kBlock pixels anchored at the
// box's corner (so a triangle of up to a block, the common small triangle,
// is one block and one classification). Each block is classified against
// the three edges exactly, in int64, at its corners: outside one edge, the
// block is skipped; inside all three, it is trivially covered and only the
// depth test runs; otherwise the edges that cross it are evaluated per pixel
// in int32 SIMD lanes (an edge crossing a block of 16 pixels varies by less
// than 2^30 over it, see below), then the depth test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gbuffer/setup.h"

namespace tessera::raster {

struct TileRect;

enum class RasterIsa { Reference, Scalar, Avx2, Avx512 };

std::string_view rasterIsaName(RasterIsa isa);
bool rasterIsaAvailable(RasterIsa isa);
RasterIsa bestRasterIsa();  // the widest walk: core/isa.h's bestIsa()

// Rasterizes setups[entries[0 .. count)] in order over rect into the depth
// and visibility planes (row stride width); returns the samples inside.
uint64_t rasterTrianglesKernel(RasterIsa isa, const TriangleSetup* setups,
                               const uint32_t* entries, size_t count, const TileRect& rect,
                               float* depth, uint32_t* visibility, int width);

}  // namespace tessera::raster
