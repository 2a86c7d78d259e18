// The instruction sets the lighting pass's SIMD kernels are compiled for
// (the shading kernel, lighting/shade_tile.h, and the culling kernels,
// lighting/cull_kernels.h), and which of them this build and CPU can run.
#pragma once

#include <string_view>

namespace tessera {

enum class KernelIsa { Scalar, Avx2, Avx512 };

std::string_view isaName(KernelIsa isa);
// The widest kernel this build has and this CPU runs.
KernelIsa bestKernelIsa();
bool kernelAvailable(KernelIsa isa);

}  // namespace tessera
