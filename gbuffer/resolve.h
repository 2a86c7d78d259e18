// Attribute resolve: after a tile is rasterized, each covered pixel's
// attributes are computed once (no work is spent on overdrawn fragments).
//
// Perspective-correct barycentrics come from intersecting the pixel's
// primary ray with the primitive's world-space triangle, in double. That is
// exact for perspective and orthographic cameras alike, and independent of
// how the clipper cut the triangle.
#pragma once

#include "core/frame_camera.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer.h"
#include "gbuffer/raster_tile.h"

namespace tessera::raster {

// Barycentrics (b0, b1, b2) of the point where the ray meets the plane of
// triangle p0 p1 p2, clamped to the triangle (snapping can put a sample a
// fraction of a pixel outside it). Returns false for a ray parallel to it.
bool rayTriangleBarycentrics(const Ray& ray, const DVec3& p0, const DVec3& p1, const DVec3& p2,
                             DVec3& bary);

// Writes every plane at every pixel of rect: the attributes where a
// primitive is visible, the empty values (GBuffer::allocate's) elsewhere.
// The barycentrics are Moller-Trumbore's with the per-primitive terms
// hoisted (resolve.cpp); in double, they match the exact intersection to
// about 1e-12 relative for any triangle that is not edge-on to the ray.
void resolveTile(const FrameGeometry& geometry, const FrameCamera& camera, const TileRect& rect,
                 GBuffer& gbuffer);

}  // namespace tessera::raster
