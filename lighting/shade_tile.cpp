#include "lighting/shade_tile.h"

namespace tessera {

// Each kernel translation unit defines one of these.
#define TESSERA_DECLARE_KERNEL(ns)                                                          \
  namespace ns {                                                                            \
  void shadeTile(const KernelOptions&, const TileShadingInput&, const LightSoAView&,        \
                 const uint32_t*, size_t, TileShadingOutput&);                              \
  void viewVectors(const float*, TileShadingInput&);                                        \
  void compose(const float*, const TileMaterial&, const TileShadingOutput&, int,            \
               TileColour&);                                                                \
  int gatherSpan(const TilePlanes&, const SpanRect&, float, const float*, const float*,      \
                 TileShadingInput&, TileVector*, int*);                                     \
  void composeSpan(const float*, const TilePlanes&, const TileVector*, int,                 \
                   const TileShadingOutput&, const SpanImage&);                             \
  }
TESSERA_DECLARE_KERNEL(kernel_scalar)
#if TESSERA_HAVE_AVX2
TESSERA_DECLARE_KERNEL(kernel_avx2)
#endif
#if TESSERA_HAVE_AVX512
TESSERA_DECLARE_KERNEL(kernel_avx512)
#endif
#undef TESSERA_DECLARE_KERNEL

LightSoAView viewOf(const LightSoA& s) { return LightSoAView{s.packed.data()}; }

TilePlanes tilePlanes(const GBuffer& gb) {
  const auto xyz = [](const Plane3& p, const float* (&dst)[3]) {
    dst[0] = p.x.data();
    dst[1] = p.y.data();
    dst[2] = p.z.data();
  };
  TilePlanes t{};
  t.visibility = gb.visibility.data();
  xyz(gb.position, t.position);
  xyz(gb.normal, t.normal);
  if (gb.hasPerPixelCoefficients()) {
    t.shininess = gb.shininess.data();
    xyz(gb.ka, t.ka);
    xyz(gb.kd, t.kd);
    xyz(gb.ks, t.ks);
    xyz(gb.ke, t.ke);
  }
  t.material = gb.material.data();
  t.table = reinterpret_cast<const float*>(gb.material_coefficients.data());
  t.table_size = uint32_t(gb.material_coefficients.size());
  return t;
}

void shadeTileKernel(KernelIsa isa, const KernelOptions& options, const TileShadingInput& in,
                     const LightSoA& soa, const uint32_t* lights, size_t light_count,
                     TileShadingOutput& out) {
  const LightSoAView view = viewOf(soa);
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512:
      kernel_avx512::shadeTile(options, in, view, lights, light_count, out);
      return;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2:
      kernel_avx2::shadeTile(options, in, view, lights, light_count, out);
      return;
#endif
    default:
      kernel_scalar::shadeTile(options, in, view, lights, light_count, out);
      return;
  }
}

void tileViewVectors(KernelIsa isa, const float eye[3], TileShadingInput& in) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512: kernel_avx512::viewVectors(eye, in); return;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2: kernel_avx2::viewVectors(eye, in); return;
#endif
    default: kernel_scalar::viewVectors(eye, in); return;
  }
}

void composeTile(KernelIsa isa, const float ambient[3], const TileMaterial& m,
                 const TileShadingOutput& sums, int count, TileColour& colour) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512: kernel_avx512::compose(ambient, m, sums, count, colour); return;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2: kernel_avx2::compose(ambient, m, sums, count, colour); return;
#endif
    default: kernel_scalar::compose(ambient, m, sums, count, colour); return;
  }
}

int gatherSpan(KernelIsa isa, const TilePlanes& planes, const SpanRect& rect, float alpha_scale,
               const float* eye, const float view[3], TileShadingInput& in,
               TileVector* vectors, int* covered) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512:
      return kernel_avx512::gatherSpan(planes, rect, alpha_scale, eye, view, in, vectors, covered);
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2:
      return kernel_avx2::gatherSpan(planes, rect, alpha_scale, eye, view, in, vectors, covered);
#endif
    default:
      return kernel_scalar::gatherSpan(planes, rect, alpha_scale, eye, view, in, vectors, covered);
  }
}

void composeSpan(KernelIsa isa, const float ambient[3], const TilePlanes& planes,
                 const TileVector* vectors, int vector_count, const TileShadingOutput& sums,
                 const SpanImage& image) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512:
      kernel_avx512::composeSpan(ambient, planes, vectors, vector_count, sums, image);
      return;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2:
      kernel_avx2::composeSpan(ambient, planes, vectors, vector_count, sums, image);
      return;
#endif
    default:
      kernel_scalar::composeSpan(ambient, planes, vectors, vector_count, sums, image);
      return;
  }
}

}  // namespace tessera
