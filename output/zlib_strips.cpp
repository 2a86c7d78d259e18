#include "output/zlib_strips.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "core/huge_pages.h"
#include "core/large_array.h"

namespace tessera {
namespace {

// The calling thread's deflate state and output room, kept from strip to
// strip: a fresh z_stream (some 270 KiB of window and hash tables) and a
// zero-filled output buffer per strip were new memory to fault in and clear
// 24 times a 1080p PNG. deflateReset gives the same bytes as a new stream.
class Deflater {
 public:
  ~Deflater() {
    if (ready_) deflateEnd(&z_);
  }
  // The stream, reset, for `level` and `strategy`; null when zlib cannot
  // start one (out of memory).
  z_stream* start(int level, int strategy) {
    if (ready_ && (level != level_ || strategy != strategy_)) {
      deflateEnd(&z_);
      ready_ = false;
    }
    if (!ready_) {
      z_ = z_stream{};
      z_.zalloc = &allocateState;
      z_.zfree = &releaseState;
      // Raw deflate (negative window bits): the zlib header and trailer are
      // the whole stream's, written once around the strips.
      if (deflateInit2(&z_, level, Z_DEFLATED, -15, 8, strategy) != Z_OK) return nullptr;
      ready_ = true;
      level_ = level;
      strategy_ = strategy;
    } else if (deflateReset(&z_) != Z_OK) {
      deflateEnd(&z_);  // the next strip starts a new stream
      ready_ = false;
      return nullptr;
    }
    return &z_;
  }
  // At least `bytes` of output room, not cleared.
  unsigned char* room(std::size_t bytes) {
    room_.resizeForOverwrite(bytes);
    return room_.data();
  }

 private:
  // The stream's window and hash tables (~270 KiB) and the output room in
  // huge pages (core/huge_pages.h): from malloc they were ~130 page faults
  // per thread and PNG, 12-15 us each on this VM.
  static voidpf allocateState(voidpf, uInt items, uInt size) {
    return large::allocateOrNull(std::size_t(items) * size, large::Accounting::Scratch);
  }
  static void releaseState(voidpf, voidpf address) { large::release(address); }

  z_stream z_{};
  bool ready_ = false;
  int level_ = 0, strategy_ = 0;
  LargeArray<unsigned char> room_{large::Accounting::Scratch};
};

}  // namespace

bool deflateStrip(const unsigned char* data, std::size_t size, int level, int strategy,
                  bool last, DeflatedStrip& out, std::string& error) {
  thread_local Deflater deflater;
  z_stream* const stream = deflater.start(level, strategy);
  if (stream == nullptr) {
    error = "zlib: cannot start deflate";
    return false;
  }
  z_stream& z = *stream;
  out.input_size = size;
  out.adler = adler32(1L, nullptr, 0);
  const std::size_t room = deflateBound(&z, uLong(size)) + 16;
  unsigned char* const buffer = deflater.room(room);
  z.next_out = buffer;
  z.avail_out = uInt(room);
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
  // At least a slab block (core/huge_pages.h), not the heap: a PNG's strips
  // of tens of KiB each, copied into new heap memory, were ~100 page faults.
  const std::size_t produced = room - z.avail_out;
  out.bytes.reserve(std::max(produced, large::kLargeBytes));
  out.bytes.resizeForOverwrite(produced);
  if (produced) std::memcpy(out.bytes.data(), buffer, produced);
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
