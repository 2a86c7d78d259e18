// Step 3 of tiled lighting (ShadeTile): one lighting tile's pixels against
// its light list, in SIMD. The tile's G-buffer values are first gathered
// into a small SoA scratch (padded to a whole number of vectors); the kernel
// streams the lights over it and returns, per pixel, the sums
//   D = sum_i w_i max(l.n, 0) Ld_i,   S = sum_i w_i S_i Ls_i,   A = sum_i w_i La_i
// with w_i = f_att spot; the caller forms ke + ka (La + A) + kd D + ks S.
// A is only summed in the OpenGL ambient mode. With KernelOptions::toon the
// factors are the toon variant's (quantized diffuse, thresholded specular).
//
// Powers use a fast exp2(log2) (lighting/fast_pow.h): relative error of
// pow below 1e-5 wherever it exceeds 1e-3, for exponents up to 8192; the
// image stays within 1e-3 relative of the exact path (tests/test_shade_tile.cpp).
#pragma once

#include <cstdint>
#include <type_traits>

#include "lighting/kernel_isa.h"
#include "lighting/light_soa.h"
#include <tessera/gbuffer.h>
#include <tessera/shading.h>

namespace tessera {

inline constexpr int kMaxTileSide = 32;  // LightingOptions::tile_size is 4..32
inline constexpr int kMaxTilePixels = kMaxTileSide * kMaxTileSide;
inline constexpr int kTileBlock = 32;
// Floats per scratch array: room for the largest tile, plus a quarter so
// that consecutive arrays start a quarter of 4 KiB apart in the L1 sets. At
// exactly 4 KiB apart, the ~30 arrays a 16x16 tile uses (each its first
// 1 KiB) all fell into the same 16 of the L1's 64 sets: more lines than it
// has ways, evicting each other between the gather, the kernel and the
// compose.
inline constexpr int kTileArray = kMaxTilePixels + kMaxTilePixels / 4;

struct alignas(64) TileShadingInput {
  // Pixels used, padded with inert pixels up to a multiple of kTileBlock,
  // the most pixels one kernel step shades (2 vectors of 16 lanes).
  int count = 0;
  alignas(64) float px[kTileArray], py[kTileArray], pz[kTileArray];
  alignas(64) float nx[kTileArray], ny[kTileArray], nz[kTileArray];
  alignas(64) float vx[kTileArray], vy[kTileArray], vz[kTileArray];
  alignas(64) float alpha[kTileArray];  // specular exponent (Blinn: k * shininess)
};

struct alignas(64) TileShadingOutput {
  alignas(64) float d_r[kTileArray], d_g[kTileArray], d_b[kTileArray];
  alignas(64) float s_r[kTileArray], s_g[kTileArray], s_b[kTileArray];
  alignas(64) float a_r[kTileArray], a_g[kTileArray], a_b[kTileArray];
};

// A tile's material coefficients (gathered like TileShadingInput) and the
// colour composed from them, for the same pixels.
struct alignas(64) TileMaterial {
  alignas(64) float ka_r[kTileArray], ka_g[kTileArray], ka_b[kTileArray];
  alignas(64) float kd_r[kTileArray], kd_g[kTileArray], kd_b[kTileArray];
  alignas(64) float ks_r[kTileArray], ks_g[kTileArray], ks_b[kTileArray];
  alignas(64) float ke_r[kTileArray], ke_g[kTileArray], ke_b[kTileArray];
};
struct alignas(64) TileColour {
  alignas(64) float r[kTileArray], g[kTileArray], b[kTileArray];
};

// What the kernels see of a LightSoA: a raw pointer (they are compiled with
// wider instruction sets and must not instantiate library inline code).
struct LightSoAView {
  const float* packed;  // LightSoA::packed
};
LightSoAView viewOf(const LightSoA& soa);

struct KernelOptions {
  SpecularModel specular = SpecularModel::Phong;
  bool gl_ambient = false;
  // The toon variant's quantized factors (ToonSettings' bands and threshold).
  bool toon = false;
  int toon_bands = 4;
  float toon_specular_threshold = 0.5f;
};

// Lights lights[0..light_count) (indices into soa) over in.count pixels.
void shadeTileKernel(KernelIsa isa, const KernelOptions& options, const TileShadingInput& in,
                     const LightSoA& soa, const uint32_t* lights, size_t light_count,
                     TileShadingOutput& out);

// in.vx/vy/vz of in.count pixels: the unit vector from each pixel's position
// towards eye (a perspective camera's view vector).
void tileViewVectors(KernelIsa isa, const float eye[3], TileShadingInput& in);

// colour = ke + ka (ambient + A) + kd D + ks S for count pixels (a multiple
// of kTileBlock), the sums D, S, A from the kernel.
void composeTile(KernelIsa isa, const float ambient[3], const TileMaterial& m,
                 const TileShadingOutput& sums, int count, TileColour& colour);

// --- Spans, straight from the G-buffer planes --------------------------------
// The pass shades a span (a band's rows of one or more neighbouring tiles
// with the same light list) reading the planes where they lie and writing
// the image rows itself, all in the kernel's instruction set: the span's
// rows are cut into vectors of the kernel's width; the covered pixels of a
// vector go to the scratch (the rest of its lanes zero), vectors with no
// covered pixel are not shaded at all. The scratch holds only what the
// light loop re-reads (positions, normals, view vectors, exponents); the
// materials are read once, by composeSpan. Each lane's result depends only
// on its own inputs (the kernel's per-block early outs skip exactly-zero
// terms), so this gives the same bits as gathering the pixels one by one.

// The G-buffer planes the span functions read, indexed by image pixel. The
// coefficients come from the per-pixel planes where shininess is not null,
// else from the material table: material[p] indexes `table`, table_size
// materials of kCoefficientFloats floats in SurfaceCoefficients' order
// (GBuffer::material_coefficients); a material outside it has zero
// coefficients, as GBuffer::coefficients gives. A vector whose covered
// pixels share a material (nearly all) reads it with one broadcast per
// coefficient, the others with a masked gather.
struct TilePlanes {
  const uint32_t* visibility;
  const float* position[3];
  const float* normal[3];
  const float* shininess;
  const float* ka[3];
  const float* kd[3];
  const float* ks[3];
  const float* ke[3];
  const uint32_t* material;
  const float* table;
  uint32_t table_size;
};
TilePlanes tilePlanes(const GBuffer& gb);

// One vector of a span's image row: lanes [0, kernel width) from image
// pixel `image` on; `lanes` has the bits of those in the span, `covered` of
// those covered. Shaded vectors (covered != 0) have their inputs at scratch
// slots [slot, slot + width).
struct TileVector {
  size_t image;
  uint32_t lanes, covered;
  int slot;
};

// Rows [y0, y1) x [x0, x1) of an image `stride` pixels wide, at most
// kMaxTilePixels pixels; x1 - x0 <= 256.
struct SpanRect {
  int x0, y0, x1, y1;
  size_t stride;
};

// Cuts the span into vectors (returned in vectors[], row by row, at most
// kMaxTilePixels of them; the count is returned), and fills in for the
// shaded ones: position, normal, alpha = alpha_scale * shininess (0 in the
// uncovered lanes), inert pixels (as composeTile's callers pad) up to a
// multiple of kTileBlock, in.count, and the view vectors: towards eye[3], or
// the constant `view` where eye is null (an orthographic camera). *covered
// is the number of covered pixels.
int gatherSpan(KernelIsa isa, const TilePlanes& planes, const SpanRect& rect, float alpha_scale,
               const float* eye, const float view[3], TileShadingInput& in,
               TileVector* vectors, int* covered);

// The span's image rows, written once: at covered pixels composeTile's
// colour (the materials read from the planes), A = 1 and count_value in the
// light-count plane (when given); 0 in all four (five) elsewhere. Whole
// aligned vectors go out as streaming stores (the caller fences).
struct SpanImage {
  float* r;
  float* g;
  float* b;
  float* a;
  float* count;  // or null
  float count_value;
  // b and a already hold 0 at every background pixel (they are the
  // G-buffer's position.x and .y, whose empty value is 0: RenderSettings::
  // image_takes_gbuffer_planes), so their background zeros are not stored:
  // pages of background are then never faulted in.
  bool background_ba_zero = false;
};
void composeSpan(KernelIsa isa, const float ambient[3], const TilePlanes& planes,
                 const TileVector* vectors, int vector_count, const TileShadingOutput& sums,
                 const SpanImage& image);

}  // namespace tessera
