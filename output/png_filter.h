// PNG row filters (PNG specification, section 9): each row of bytes becomes
// a filter-type byte and the bytes' differences from their left, upper or
// predicted neighbours, which deflate then compresses better.
#pragma once

#include <cstddef>

#include <tessera/image_output.h>

namespace tessera {

// Filters `row` (row_bytes bytes; `previous` is the row above, or null for
// the first row) into out[0] = the filter type and out[1..row_bytes].
// `bpp` is the bytes per pixel (the filters' left neighbour distance).
// PngFilter::Adaptive picks, per row, the type whose output has the least
// sum of absolute values (as signed bytes): libpng's heuristic.
// None, Sub and Up (the CLI's default) run as plain byte loops the compiler
// vectorizes, in the adaptive choice too; Average and Paeth byte by byte.
void filterPngRow(PngFilter filter, const unsigned char* row, const unsigned char* previous,
                  std::size_t row_bytes, std::size_t bpp, unsigned char* out);

// The same, every type through the one byte-by-byte loop: the reference the
// tests compare filterPngRow with.
void filterPngRowReference(PngFilter filter, const unsigned char* row,
                           const unsigned char* previous, std::size_t row_bytes, std::size_t bpp,
                           unsigned char* out);

}  // namespace tessera
