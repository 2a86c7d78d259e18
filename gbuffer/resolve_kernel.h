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

#include "gbuffer/primitive_table.h"
#include "gbuffer/resolve.h"

namespace tessera::raster {

struct ResolveSegmentInput {
  const PrimitiveResolve* entries;  // the tile's prepared primitives
  // Per pixel: the index of its entry in entries, < 0 where uncovered; the
  // kernel turns it into a byte offset (so entries * sizeof(PrimitiveResolve)
  // must fit in int32).
  const int32_t* entry;
  const double* a;            // per pixel: its image-plane x (resolve.cpp's ImagePlane::a)
  int count = 0;              // pixels in the segment, at most kResolveSegment
  double row_dir[3];          // the ray direction through (x, y) is row_dir + a right
  double right[3];
  double row_dir_down[3];     // the ray direction through (x, y + 1) is row_dir_down + a right
  double da = 0.0;            // one pixel step in a (ImagePlane::da)
  float eye[3], forward[3];   // for the view depth
  bool gouraud = false;       // also the three Gouraud colour planes
  // The coefficient planes (ka .. shininess) too; without, the kernel
  // leaves them as they are (the G-buffer has no per-pixel coefficients).
  bool coefficients = true;
};

inline constexpr int kResolveSegment = 64;
// The stage planes the kernel writes, in resolve.cpp's Stage order: view
// depth, position xyz, normal xyz, ka, kd, ks, ke (xyz each), shininess.
inline constexpr int kResolveKernelPlanes = 20;

// Writes planes [0, kResolveKernelPlanes) of stage (kResolveSegment floats
// each, contiguous) for in.count pixels, the empty values where uncovered
// (planes 7 .. 19, the coefficients, only with in.coefficients); with
// in.gouraud also the Gouraud colour planes that follow them.
// Returns the pixels (bit i: pixel i) the caller must resolve itself: those
// of shaded primitives that are not simd_textured among them.
uint64_t resolveSegmentAvx512(const ResolveSegmentInput& in, float* stage);

// primitive_table.h's indexRow with AVX-512: 16 pixels compared with their
// left neighbours at once, the table asked once per run, the numbers
// stored 16 at a time. The same numbers, entered in the same order.
void indexRowAvx512(const uint32_t* row, int w, PrimitiveTable& table, int32_t* out);

// The kernel's texture sampler on its own (for the tests): sampleSlot at
// `lanes` (at most 8) points, uv and derivatives per lane, into rgba[c * 8 +
// lane], the same bits as sampleSlot. The slot must be simd (TextureSlot).
void sampleSlotAvx512(const TextureSlot& slot, int lanes, const float* u, const float* v,
                      const float* dudx, const float* dvdx, const float* dudy, const float* dvdy,
                      float* rgba);

}  // namespace tessera::raster
