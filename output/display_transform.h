// The 8-bit PNG's display transform for a row of pixels: displayColor
// (output/tonemap.h) then srgbQuantize8 (output/srgb_quantize.h) per
// channel, written interleaved RGB. The scalar loop is the reference; the
// AVX-512 kernel (display_transform_avx512.cpp) writes the same bytes for
// every input and is chosen at run time where the CPU has it.
#pragma once

#include <cstddef>

#include "core/isa.h"
#include <tessera/image_output.h>

namespace tessera {

// The reference: displayColor and srgbQuantize8, one pixel at a time.
void displayRow8Scalar(Tonemap op, double scale, const float* r, const float* g, const float* b,
                       std::size_t n, unsigned char* out);

// Isa::Avx512 where built and run by this CPU, else Isa::Scalar (there is
// no AVX2 kernel); Scalar while forceScalarDisplayRows(true) is in effect.
Isa displayRowIsa();
// For tests: writePng's rows through the scalar reference (process-wide).
void forceScalarDisplayRows(bool scalar);

// n pixels of planes r, g, b into out[3 * n] with the kernel for `isa`
// (one that displayRowIsa() could return; others run the scalar loop).
void displayRow8(Isa isa, Tonemap op, double scale, const float* r, const float* g,
                 const float* b, std::size_t n, unsigned char* out);

}  // namespace tessera
