// Attribute resolve: after a tile is rasterized, each covered pixel's
// attributes are computed once (no work is spent on overdrawn fragments).
//
// Perspective-correct barycentrics come from intersecting the pixel's
// primary ray with the primitive's world-space triangle, in double. That is
// exact for perspective and orthographic cameras alike, and independent of
// how the clipper cut the triangle.
//
// Textured materials: texture coordinates are interpolated with those
// barycentrics, and their screen-space derivatives (for mip selection) come
// analytically from the same ray-plane intersection at the neighbouring
// pixel centres (x + 1, y) and (x, y + 1) -- no quads, no finite differences
// between pixels of different triangles. Sampling goes through the
// material's TextureSlots (plain pointers resolved once per frame).
//
// Alpha-masked materials (alphaMode MASK) are tested per fragment in the
// raster walk, before the depth write, with AlphaTest below: the same
// barycentrics and footprint as the resolve, so the cut-out a pixel shows is
// the one its depth has.
#pragma once

#include <tessera/frame_camera.h>
#include "gbuffer/frame_geometry.h"
#include <tessera/gbuffer.h>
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
// With simd (and an AVX-512 build and CPU), the common pixels go through
// the SIMD kernel (gbuffer/resolve_kernel.h), which writes the same bits.
// The per-pixel coefficient planes are written when the G-buffer has them
// (GBuffer::hasPerPixelCoefficients), the material plane always.
// With planes_zero, the planes whose empty value is zero (all but depth,
// visibility, view_depth and material) hold zero bits at rect's pixels
// already (fresh memory, GBuffer::reshape): their zeros are then not written
// where a whole 64-byte line of a plane shows no primitive.
void resolveTile(const FrameGeometry& geometry, const FrameCamera& camera, const TileRect& rect,
                 GBuffer& gbuffer, bool simd = true, bool planes_zero = false);
// Whether resolveTile's SIMD kernel is in this build and runs on this CPU.
bool resolveKernelAvailable();

// What the resolve needs of one primitive, computed once per tile run and
// kept in a small cache: many pixels in a row (and in the next row) share it.
//
// Moller-Trumbore's barycentrics for a ray o + t d and triangle p0 p1 p2
// (e1 = p1 - p0, e2 = p2 - p0, tv = o - p0) are
//   det = e1 . (d x e2) = d . (e2 x e1)
//   b1  = tv . (d x e2) / det = d . (e2 x tv) / det
//   b2  = d . (tv x e1) / det,
// by the cyclic symmetry of the triple product. For a perspective camera o is
// the eye for every pixel, so e2 x e1, e2 x tv and tv x e1 are per-primitive
// constants and each pixel costs three dot products and a division (d need
// not be unit: the ratios do not depend on its length). For an orthographic
// camera d is the constant forward vector and o moves: det, d x e2 and
// e1 x d are the constants, and b1 = tv . (d x e2) / det, b2 = tv . (e1 x d) / det.
struct PrimitiveResolve {
  uint32_t visibility = kNoPrimitive;
  bool solvable = false;     // det != 0 and finite (for orthographic, the constant det)
  DVec3 p0, p1, p2;
  DVec3 det_v, b1_v, b2_v;   // perspective: dot with d; orthographic: dot with tv
  double inv_det = 0.0;      // orthographic only
  Vec3 n0, n1, n2;           // vertex normals
  const Material* material = nullptr;
  uint32_t material_index = kNoMaterial;  // into the frame's (the scene's) materials
  // The material's ka, kd, ks, ke (xyz each) and shininess, in that order:
  // what an untextured primitive writes, where the SIMD kernel reads it.
  float coefficients[13];
  Vec3 c0{0.0f}, c1{0.0f}, c2{0.0f};  // Gouraud colours of the drawn side
  // Textures and vertex colours (frame_geometry's MaterialTextures).
  const MaterialTextures* textures = nullptr;
  bool colored = false;       // some vertex colour is not white
  bool shaded = false;        // textured or colored: the coefficients vary per pixel
  // Textured, without vertex colours, every texture within the SIMD
  // sampler's limits (TextureSlot::simd) and tangents where normal-mapped:
  // the SIMD kernel resolves it (textures included) without the scalar path.
  bool simd_textured = false;
  // Filled only for textured materials (uv) and normal-mapped ones (tangent).
  bool has_tangents = false;
  Vec2 uv[2][3];              // TEXCOORD_0 and _1 of the three vertices
  Vec4 color[3];              // COLOR_0 (when the frame has vertex colours)
  Vec4 tangent[3];            // world tangents

  // The fallback where the interpolated vertex normals cancel.
  Vec3 faceNormal() const;
};


void preparePrimitive(const FrameGeometry& g, const FrameCamera& camera, bool perspective,
                      bool gouraud, uint32_t vis, PrimitiveResolve& r);

// Texture coordinates of both sets at a sample and their derivatives per
// pixel step in x and y.
struct UvFootprint {
  Vec2 uv[2], dx[2], dy[2];
};

// The alpha test of alphaMode MASK materials: base-colour alpha (factor x
// texture x COLOR_0) at the pixel's sample against alphaCutoff.
class AlphaTest {
 public:
  AlphaTest(const FrameGeometry& geometry, const FrameCamera& camera);
  bool masked(uint32_t visibility) const {
    return geometry_->material_textures[geometry_->material[primitiveOf(visibility)]].masked;
  }
  void prepare(uint32_t visibility);  // the triangle the next passes() calls test
  bool passes(int x, int y) const;

 private:
  const FrameGeometry* geometry_;
  const FrameCamera* camera_;
  bool perspective_;
  PrimitiveResolve primitive_;
};

}  // namespace tessera::raster
