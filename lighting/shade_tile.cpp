#include "lighting/shade_tile.h"

#include "core/cpu_features.h"

namespace tessera {

// Each kernel translation unit defines one of these.
#define TESSERA_DECLARE_KERNEL(ns)                                                          \
  namespace ns {                                                                            \
  void shadeTile(const KernelOptions&, const TileShadingInput&, const LightSoAView&,        \
                 const uint32_t*, size_t, TileShadingOutput&);                              \
  }
TESSERA_DECLARE_KERNEL(kernel_scalar)
#if TESSERA_HAVE_AVX2
TESSERA_DECLARE_KERNEL(kernel_avx2)
#endif
#if TESSERA_HAVE_AVX512
TESSERA_DECLARE_KERNEL(kernel_avx512)
#endif
#undef TESSERA_DECLARE_KERNEL

LightSoAView viewOf(const LightSoA& s) {
  return LightSoAView{s.kind.data(),     s.hard_edged.data(), s.px.data(),    s.py.data(),
                      s.pz.data(),       s.sx.data(),         s.sy.data(),    s.sz.data(),
                      s.att_a.data(),    s.att_b.data(),      s.att_c.data(), s.inv_range2.data(),
                      s.radius2.data(),  s.cos_outer.data(),  s.inv_cone.data(),
                      s.exponent.data(), s.ld_r.data(),       s.ld_g.data(),  s.ld_b.data(),
                      s.ls_r.data(),     s.ls_g.data(),       s.ls_b.data(),  s.la_r.data(),
                      s.la_g.data(),     s.la_b.data(),       s.packed.data()};
}

std::string_view isaName(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::Scalar: return "scalar";
    case KernelIsa::Avx2: return "avx2";
    case KernelIsa::Avx512: return "avx512";
  }
  return "?";
}

bool kernelAvailable(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::Scalar:
      return true;
    case KernelIsa::Avx2:
#if TESSERA_HAVE_AVX2
      return cpuHasAvx2Fma();
#else
      return false;
#endif
    case KernelIsa::Avx512:
#if TESSERA_HAVE_AVX512
      return cpuHasAvx512f();
#else
      return false;
#endif
  }
  return false;
}

KernelIsa bestKernelIsa() {
  static const KernelIsa best = kernelAvailable(KernelIsa::Avx512) ? KernelIsa::Avx512
                                : kernelAvailable(KernelIsa::Avx2) ? KernelIsa::Avx2
                                                                   : KernelIsa::Scalar;
  return best;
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

}  // namespace tessera
