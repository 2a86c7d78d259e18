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
  void gatherInputs(const TilePlanes&, const TileRun*, int, int, float, const float*,       \
                    const float*, TileShadingInput&);                                       \
  void composeRuns(const float*, const TilePlanes&, const TileRun*, int,                    \
                   const TileShadingOutput&, TileColour&);                                  \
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

void gatherTileInputs(KernelIsa isa, const TilePlanes& planes, const TileRun* runs,
                      int run_count, int n, float alpha_scale, const float* eye,
                      const float view[3], TileShadingInput& in) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512:
      kernel_avx512::gatherInputs(planes, runs, run_count, n, alpha_scale, eye, view, in);
      return;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2:
      kernel_avx2::gatherInputs(planes, runs, run_count, n, alpha_scale, eye, view, in);
      return;
#endif
    default:
      kernel_scalar::gatherInputs(planes, runs, run_count, n, alpha_scale, eye, view, in);
      return;
  }
}

void composeTileRuns(KernelIsa isa, const float ambient[3], const TilePlanes& planes,
                     const TileRun* runs, int run_count, const TileShadingOutput& sums,
                     TileColour& colour) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512:
      kernel_avx512::composeRuns(ambient, planes, runs, run_count, sums, colour);
      return;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2:
      kernel_avx2::composeRuns(ambient, planes, runs, run_count, sums, colour);
      return;
#endif
    default:
      kernel_scalar::composeRuns(ambient, planes, runs, run_count, sums, colour);
      return;
  }
}

}  // namespace tessera
