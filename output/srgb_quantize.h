// sRGB encoding and quantization of display values in [0, 1], the last step
// of the PNG display transform: round(max * srgb(x)).
//
// The 8-bit path looks the code up instead of calling pow: the code is a
// non-decreasing function of x, so it is the number of the 255 thresholds
// (the smallest doubles reaching codes 1..255, found once by bisection over
// the reference itself) at or below x, bit-identical to the reference.
#pragma once

#include <cstdint>

namespace tessera {

// The sRGB transfer function (IEC 61966-2-1) in double: at 16 bits float's
// rounding of the encoded value would move some samples by one step.
double srgbEncode(double x);

// The references: lround(255 * srgb(x)) and lround(65535 * srgb(x)), x
// clamped to [0, 1] (NaN: 0).
int srgbQuantize8Reference(double x);
int srgbQuantize16(double x);

// srgbQuantize8Reference by threshold lookup: the code at the start of
// one of 4096 buckets, plus one if x reaches the next threshold. The tables are built on
// first use, thread-safely.
int srgbQuantize8(double x);

}  // namespace tessera
