// The machine's fp32 FMA peak, measured: independent FMA chains in the
// widest vectors the CPU runs, on every thread of the caller's arena.
#pragma once

namespace tessera::bench {

// GFLOP/s (an FMA counts as two flops) over about `seconds`, and the width used.
struct FmaPeak {
  double gflops;
  const char* isa;
};
FmaPeak measureFmaPeak(double seconds);

}  // namespace tessera::bench
