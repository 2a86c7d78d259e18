// The lighting pass's SIMD kernels (the shading kernel, lighting/shade_tile.h,
// and the culling kernels, lighting/cull_kernels.h) are chosen by the one
// instruction-set enum of core/isa.h; these names are the lighting layer's
// words for it.
#pragma once

#include "core/isa.h"

namespace tessera {

using KernelIsa = Isa;

inline KernelIsa bestKernelIsa() { return bestIsa(); }
inline bool kernelAvailable(KernelIsa isa) { return isaAvailable(isa); }

}  // namespace tessera
