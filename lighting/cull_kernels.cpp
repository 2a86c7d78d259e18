#include "lighting/cull_kernels.h"

namespace tessera {

// Each kernel translation unit (cull_kernels_{scalar,avx2,avx512}.cpp)
// defines these in its own namespace.
#define TESSERA_DECLARE_CULL_KERNELS(ns)                                                      \
  namespace ns {                                                                              \
  void depthColumns(const float*, const uint32_t*, size_t, int, int, uint32_t, float*,        \
                    float*);                                                                  \
  void sliceColumns(const float*, const uint32_t*, size_t, int, int, uint32_t, const float*,  \
                    const float*, uint32_t*);                                                 \
  void lightRects(const RectCamera&, const LightSpheres&, LightRects&);                       \
  size_t binLight(const TileBoundsView&, const LightRect&, uint32_t, uint32_t*, uint32_t*,    \
                  uint32_t*);                                                                 \
  size_t binLightClusters(const TileBoundsView&, const LightRect&, uint32_t, uint32_t*,       \
                          uint32_t*, uint32_t*);                                              \
  constexpr CullKernels kKernels{depthColumns, sliceColumns, lightRects, binLight,            \
                                 binLightClusters};                                           \
  }
TESSERA_DECLARE_CULL_KERNELS(cull_scalar)
#if TESSERA_HAVE_AVX2
TESSERA_DECLARE_CULL_KERNELS(cull_avx2)
#endif
#if TESSERA_HAVE_AVX512
TESSERA_DECLARE_CULL_KERNELS(cull_avx512)
#endif
#undef TESSERA_DECLARE_CULL_KERNELS

const CullKernels& cullKernels(KernelIsa isa) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512: return cull_avx512::kKernels;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2: return cull_avx2::kKernels;
#endif
    default: return cull_scalar::kKernels;
  }
}

}  // namespace tessera
