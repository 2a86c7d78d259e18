// The AVX-512 display-transform kernel's entry point (flags on its own file,
// output/CMakeLists.txt); output/display_transform.h chooses it.
#pragma once

#include <cstddef>

#include <tessera/image_output.h>

namespace tessera {

// displayRow8Scalar's bytes, eight pixels per step in double (AVX-512F).
void displayRow8Avx512(Tonemap op, double scale, const float* r, const float* g, const float* b,
                       std::size_t n, unsigned char* out);

// For the tests: the kernel's display colours (displayColor's doubles) of
// eight pixels, out[8 * channel + lane], before quantization.
void displayColors8Avx512(Tonemap op, double scale, const float* r, const float* g,
                          const float* b, double* out);

}  // namespace tessera
