// The set-up triangles of a frame's binning chunks, packed in one array.
//
// A chunk learns how many setups it makes only by making them (culling,
// degenerate triangles, clipped fans), so it sets them up in its thread's
// scratch and then claims exactly that many here, and copies them in. Only
// the setups drawn are ever touched: reserving each chunk's worst case
// instead (4096 setups, 311 KB, a 512 KB size class) faulted in 30 MB of
// huge pages for the 7.6 MB that the 240,000-triangle field draws.
//
// Claims are an atomic bump, so which chunk lands where depends on the
// threads' timing, but nothing reads the setups by address: a tile walks its
// chunks in draw order, each through its own pointer.
#pragma once

#include <atomic>
#include <cstddef>

#include "gbuffer/setup.h"

namespace tessera::raster {

class SetupStore {
 public:
  SetupStore() = default;
  ~SetupStore();
  SetupStore(const SetupStore&) = delete;
  SetupStore& operator=(const SetupStore&) = delete;
  SetupStore(SetupStore&& o) noexcept;
  SetupStore& operator=(SetupStore&& o) noexcept;

  // Forgets the setups claimed and makes room for at least `setups` (mapped,
  // not touched: the claims fault in what they fill). Keeps the room it has
  // when that is enough and not far more (4x, or 8 MiB over). Not
  // thread-safe.
  void reset(size_t setups);
  // Room for n setups, contiguous, valid until the next reset(); null when
  // the room is used up (the caller keeps those setups itself). Thread-safe.
  TriangleSetup* claim(size_t n);
  // Setups asked for since reset(), those refused included: the room a
  // frame of the same scene needs.
  size_t claimed() const { return used_.load(std::memory_order_relaxed); }
  size_t capacity() const { return room_.capacity; }
  // Room for `setups` from the next reset() on, mapped now (not touched),
  // the setups claimed so far kept until then; nothing where the memory
  // cannot be had. Not thread-safe.
  void reserveForNext(size_t setups);

 private:
  struct Room {
    TriangleSetup* data = nullptr;
    size_t capacity = 0;
  };
  static Room allocate(size_t setups);
  static void release(Room& room);

  Room room_, next_;  // next_: reserveForNext's, taken by reset()
  std::atomic<size_t> used_{0};
};

}  // namespace tessera::raster
