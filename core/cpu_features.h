// What this CPU runs, for choosing among the kernels that are compiled once
// per instruction set (lighting/shade_tile*, gbuffer/raster_tile*). False on
// CPUs that are not x86-64.
#pragma once

namespace tessera {

bool cpuHasAvx2Fma();  // AVX2 and FMA3
bool cpuHasAvx512f();

}  // namespace tessera
