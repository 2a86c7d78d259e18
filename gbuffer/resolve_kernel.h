// The resolve's per-pixel arithmetic in SIMD, for the common case: a
// perspective camera and primitives whose coefficients are their material's
// (no texture, no vertex colour) or textured ones (PrimitiveResolve::
// simd_textured: footprint, trilinear sampling, the metallic-roughness
// mapping and the normal map per lane), with or without Gouraud colours.
// Eight pixels per step: the barycentrics and the position in double (8
// lanes of AVX-512), the rest in float. The primitives of a group are
// broadcast and blended lane by lane: gathering them per lane was measured
// slower than the scalar code.
//
// The kernel repeats resolve.cpp's scalar expressions (and
// scene/texture_sampling.h's sampler) operation for operation, in the same
// order, without contraction (-ffp-contract=off on both files), so it
// writes the same bits; tests compare the two. The pixels it leaves (vertex
// colours, a second textured material in one group of 8, and where the
// interpolated normal vanishes: the face-normal fallback) are returned in a
// mask for the scalar code.
#pragma once

#include <cstdint>

#include "gbuffer/resolve.h"

namespace tessera::raster {

struct ResolveSegmentInput {
  const PrimitiveResolve* entries;  // the tile's prepared primitives
  const int32_t* offset;      // per pixel: byte offset of its entry; < 0 where uncovered
  int count = 0;              // pixels in the segment, at most kResolveSegment
  int x0 = 0;                 // the first pixel's column
  int width = 0;              // image width
  double half_width = 0.0;    // FrameCamera::half_width
  double row_dir[3];          // the ray direction through (x, y) is row_dir + a right
  double right[3];
  double row_dir_down[3];     // the ray direction through (x, y + 1) is row_dir_down + a right
  double da = 0.0;            // one pixel step in a (ImagePlane::da)
  float eye[3], forward[3];   // for the view depth
  bool gouraud = false;       // also the three Gouraud colour planes
};

inline constexpr int kResolveSegment = 64;
// The stage planes the kernel writes, in resolve.cpp's Stage order: view
// depth, position xyz, normal xyz, ka, kd, ks, ke (xyz each), shininess.
inline constexpr int kResolveKernelPlanes = 20;

// Writes planes [0, kResolveKernelPlanes) of stage (kResolveSegment floats
// each, contiguous) for in.count pixels, the empty values where uncovered;
// with in.gouraud also the Gouraud colour planes that follow them.
// Returns the pixels (bit i: pixel i) the caller must resolve itself.
uint64_t resolveSegmentAvx512(const ResolveSegmentInput& in, float* stage);

// The kernel's texture sampler on its own (for the tests): sampleSlot at
// `lanes` (at most 8) points, uv and derivatives per lane, into rgba[c * 8 +
// lane], the same bits as sampleSlot. The slot must be simd (TextureSlot).
void sampleSlotAvx512(const TextureSlot& slot, int lanes, const float* u, const float* v,
                      const float* dudx, const float* dvdx, const float* dudy, const float* dvdy,
                      float* rgba);

}  // namespace tessera::raster
