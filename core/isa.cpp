#include "core/isa.h"

#include "core/cpu_features.h"

namespace tessera {

std::string_view isaName(Isa isa) {
  switch (isa) {
    case Isa::Scalar: return "scalar";
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
  }
  return "?";
}

bool isaAvailable(Isa isa) {
  switch (isa) {
    case Isa::Scalar:
      return true;
    case Isa::Avx2:
#if TESSERA_HAVE_AVX2
      return cpuHasAvx2Fma();
#else
      return false;
#endif
    case Isa::Avx512:
#if TESSERA_HAVE_AVX512
      return cpuHasAvx512f();
#else
      return false;
#endif
  }
  return false;
}

Isa bestIsa() {
  static const Isa best = isaAvailable(Isa::Avx512) ? Isa::Avx512
                          : isaAvailable(Isa::Avx2) ? Isa::Avx2
                                                    : Isa::Scalar;
  return best;
}

}  // namespace tessera
