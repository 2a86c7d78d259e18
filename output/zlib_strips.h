// One zlib stream (RFC 1950) made of independently deflated strips, so that
// the strips compress in parallel: every strip but the last ends with a sync
// flush (byte-aligned, not final), the last with the final block, and the
// stream's Adler-32 is combined from the strips' (adler32_combine), as pigz
// does. Each strip starts with an empty window: a little larger than one
// deflate of the whole, and the same bytes for any thread count.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/large_array.h"

namespace tessera {

struct DeflatedStrip {
  LargeArray<unsigned char> bytes;  // raw deflate data
  unsigned long adler = 1;           // Adler-32 of the strip's input
  std::size_t input_size = 0;
};

// Deflates one strip's input at zlib `level` (0..9) with zlib `strategy`
// (Z_DEFAULT_STRATEGY, Z_FILTERED, Z_RLE, ...), as the last strip of the
// stream or not. False (and `error` set) only when zlib fails, which is out
// of memory.
bool deflateStrip(const unsigned char* data, std::size_t size, int level, int strategy,
                  bool last, DeflatedStrip& out, std::string& error);

// The zlib header for `level` (CMF = 0x78: deflate, 32 KiB window).
void zlibHeader(int level, unsigned char out[2]);

// The stream's Adler-32 (big-endian after the last strip) from the strips'.
unsigned long combinedAdler(const std::vector<DeflatedStrip>& strips);

}  // namespace tessera
