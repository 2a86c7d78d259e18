#include "output/zlib_strips.h"

#include <zlib.h>

#include <algorithm>

namespace tessera {

bool deflateStrip(const unsigned char* data, std::size_t size, int level, int strategy,
                  bool last, DeflatedStrip& out, std::string& error) {
  z_stream z{};
  // Raw deflate (negative window bits): the zlib header and trailer are the
  // whole stream's, written once around the strips.
  if (deflateInit2(&z, level, Z_DEFLATED, -15, 8, strategy) != Z_OK) {
    error = "zlib: cannot start deflate";
    return false;
  }
  out.input_size = size;
  out.adler = adler32(1L, nullptr, 0);
  out.bytes.resize(deflateBound(&z, uLong(size)) + 16);
  z.next_out = out.bytes.data();
  z.avail_out = uInt(out.bytes.size());
  // zlib counts in uInt: feed at most 1 GiB at a time.
  constexpr std::size_t kPiece = std::size_t{1} << 30;
  std::size_t done = 0;
  int rc = Z_OK;
  do {
    const std::size_t piece = std::min(kPiece, size - done);
    out.adler = adler32_z(out.adler, data + done, piece);
    z.next_in = const_cast<unsigned char*>(data + done);
    z.avail_in = uInt(piece);
    done += piece;
    const bool end = done == size;
    rc = deflate(&z, end ? (last ? Z_FINISH : Z_SYNC_FLUSH) : Z_NO_FLUSH);
  } while (done < size && rc == Z_OK);
  const bool good = last ? rc == Z_STREAM_END : rc == Z_OK && z.avail_in == 0;
  out.bytes.resize(out.bytes.size() - z.avail_out);
  deflateEnd(&z);
  if (!good) error = "zlib: deflate failed";
  return good;
}

void zlibHeader(int level, unsigned char out[2]) {
  // FLEVEL as zlib writes it; FCHECK makes CMF * 256 + FLG a multiple of 31.
  const int flevel = level <= 1 ? 0 : level <= 5 ? 1 : level == 6 ? 2 : 3;
  const int cmf = 0x78;
  int flg = flevel << 6;
  flg += (31 - (cmf * 256 + flg) % 31) % 31;
  out[0] = static_cast<unsigned char>(cmf);
  out[1] = static_cast<unsigned char>(flg);
}

unsigned long combinedAdler(const std::vector<DeflatedStrip>& strips) {
  unsigned long adler = adler32(1L, nullptr, 0);
  for (const DeflatedStrip& s : strips) {
    adler = adler32_combine64(adler, s.adler, static_cast<z_off64_t>(s.input_size));
  }
  return adler;
}

}  // namespace tessera
