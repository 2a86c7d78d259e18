// The instruction sets Tessera's SIMD kernels are compiled for, each in its
// own translation unit with its flags (the tile walk, the resolve, the
// lighting and culling kernels), and which of them this build has and this
// CPU runs: the one place that decides, for every kernel table.
#pragma once

#include <string_view>

namespace tessera {

enum class Isa { Scalar, Avx2, Avx512 };

std::string_view isaName(Isa isa);  // "scalar", "avx2", "avx512"
// Built (TESSERA_SIMD on x86-64) and run by this CPU; Scalar always.
bool isaAvailable(Isa isa);
// The widest available one.
Isa bestIsa();

}  // namespace tessera
