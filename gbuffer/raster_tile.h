// Tile rasterization: one tile's binned triangles into the G-buffer's depth
// and visibility planes. A tile is rasterized by one thread at a time, so
// no pixel is ever locked. This is the scalar reference walk: fixed-point
// edge functions stepped per pixel, the top-left rule, a depth test on
// reversed Z (greater is nearer; ties keep the earlier triangle).
#pragma once

#include "gbuffer/bin.h"
#include <tessera/gbuffer.h>
#include "gbuffer/raster_kernel.h"

namespace tessera {
struct FrameGeometry;
struct FrameCamera;
}  // namespace tessera

namespace tessera::raster {

class AlphaTest;

// Pixel rectangle [x0, x1) x [y0, y1) of tile t.
struct TileRect {
  int x0, y0, x1, y1;
};
TileRect tileRect(const TileGrid& grid, int tile);

// Rasterizes one triangle over the part of it inside rect; returns the
// number of samples inside it (before the depth test).
// This is the reference the SIMD kernels (gbuffer/raster_kernel.h) are
// tested against.
uint64_t rasterTriangle(const TriangleSetup& s, const TileRect& rect, GBuffer& gbuffer);
uint64_t rasterTriangle(const TriangleSetup& s, const TileRect& rect, float* depth,
                        uint32_t* visibility, int width);

// The reference walk with the alpha test of a MASK material (resolve.h's
// AlphaTest, prepared for this triangle): a covered sample that passes the
// depth test is written only where base-colour alpha >= alphaCutoff.
uint64_t rasterMaskedTriangle(const TriangleSetup& s, const TileRect& rect, float* depth,
                              uint32_t* visibility, int width, const AlphaTest& alpha);

// Sets rect's depth to -1 and visibility to kNoPrimitive.
void clearTile(const TileRect& rect, GBuffer& gbuffer);

// Clears tile t, then rasterizes every chunk's triangles binned to it, in
// draw order, with the given walk; returns the samples inside triangles.
// With the frame's geometry and camera, triangles of MASK materials take the
// alpha-tested reference walk (runs of the others stay on the given kernel);
// without them, or when the frame has no masked material, every triangle
// takes the kernel.
uint64_t rasterTile(const BinnedFrame& frame, int tile, GBuffer& gbuffer,
                    RasterIsa isa = bestRasterIsa(), const FrameGeometry* geometry = nullptr,
                    const FrameCamera* camera = nullptr);

}  // namespace tessera::raster
