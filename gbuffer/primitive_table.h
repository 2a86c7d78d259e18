// The distinct primitives a tile shows, numbered in first-seen order: the
// resolve prepares each once (resolve.cpp's TilePrimitives) and gives every
// pixel the number of its primitive's entry.
//
// A 64x64 tile of tiny triangles shows several hundred primitives whose ids
// span thousands (a sphere's rings), so a cache indexed by id modulo its
// size thrashed (measured: 2.2 preparations per visible primitive and tile,
// plus as many again on conflicts); an open-addressing table finds each
// distinct primitive once. One per thread, reused from tile to tile: a stamp
// per tile marks the live slots, so nothing is cleared. The load factor
// stays at most 1/2: the table starts small enough for L1 (sized for every
// pixel of a 64x64 tile, 8192 slots, it missed L1 on every look-up) and
// grows, only, for tiles that show more.
//
// Also the row scans that fill the per-pixel numbers: the scalar one here,
// an AVX-512 one in resolve_avx512.cpp (gbuffer/resolve_kernel.h), the same
// numbers.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <tessera/gbuffer.h>

namespace tessera::raster {

class PrimitiveTable {
 public:
  // A new tile: nothing entered.
  void begin() {
    if (table_.empty()) resize(kInitialSlots);
    if (++stamp_ == 0) {  // wrapped: every slot's stamp could look live
      std::fill(table_.begin(), table_.end(), Slot{});
      stamp_ = 1;
    }
    order_.clear();
  }

  // The entry number of a covered visibility, entering it when new.
  int32_t entryOf(uint32_t vis) {
    size_t slot = (vis * 0x9E3779B1u) >> shift_;  // Fibonacci hashing
    while (table_[slot].stamp == stamp_ && table_[slot].visibility != vis)
      slot = (slot + 1) & mask_;
    if (table_[slot].stamp == stamp_) return table_[slot].entry;
    const int32_t entry = int32_t(order_.size());
    table_[slot] = Slot{vis, stamp_, entry};
    order_.push_back(vis);
    if (2 * order_.size() > table_.size()) grow();
    return entry;
  }

  // The visibilities entered since begin(), by entry number.
  const std::vector<uint32_t>& order() const { return order_; }

 private:
  struct Slot {
    uint32_t visibility = kNoPrimitive;
    uint32_t stamp = 0;
    int32_t entry = -1;
  };
  static constexpr size_t kInitialSlots = 1024;

  void resize(size_t slots) {
    table_.assign(slots, Slot{});
    mask_ = slots - 1;
    shift_ = 32 - __builtin_ctzll(slots);
  }
  // Twice the slots, every primitive seen so far entered again.
  void grow() {
    resize(table_.size() * 2);
    stamp_ = 1;
    for (size_t k = 0; k < order_.size(); ++k) {
      size_t slot = (order_[k] * 0x9E3779B1u) >> shift_;
      while (table_[slot].stamp == stamp_) slot = (slot + 1) & mask_;
      table_[slot] = Slot{order_[k], stamp_, int32_t(k)};
    }
  }

  std::vector<Slot> table_;
  uint32_t stamp_ = 0;
  size_t mask_ = 0;
  int shift_ = 32;
  std::vector<uint32_t> order_;  // distinct visibilities, first seen first
};

// out[x] = the entry number of row[x]'s primitive, -1 where uncovered, for
// x in [0, w). A triangle covers a few pixels in a row, so the table is
// asked once per run of equal visibilities.
inline void indexRow(const uint32_t* row, int w, PrimitiveTable& table, int32_t* out) {
  uint32_t last_vis = kNoPrimitive;
  int32_t last_entry = -1;
  for (int x = 0; x < w; ++x) {
    const uint32_t vis = row[x];
    if (vis != last_vis) {
      last_vis = vis;
      last_entry = isCovered(vis) ? table.entryOf(vis) : -1;
    }
    out[x] = last_entry;
  }
}

}  // namespace tessera::raster
