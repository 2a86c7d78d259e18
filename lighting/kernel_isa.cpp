#include "lighting/kernel_isa.h"

#include "core/cpu_features.h"

namespace tessera {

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

}  // namespace tessera
