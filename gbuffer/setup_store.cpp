#include "gbuffer/setup_store.h"

#include <utility>

#include "core/huge_pages.h"

namespace tessera::raster {

SetupStore::Room SetupStore::allocate(size_t setups) {
  const large::Block b = large::allocate(setups * sizeof(TriangleSetup), false);
  return Room{static_cast<TriangleSetup*>(b.data), b.bytes / sizeof(TriangleSetup)};
}

namespace {
// Room kept for a smaller frame: up to 4x what it needs, or 8 MiB more.
// Beyond that it is given back (a renderer that drew a 240k-triangle scene
// and then draws small ones would keep 18 MB mapped, 7.6 MB resident).
bool keeps(size_t capacity, size_t setups) {
  const size_t slack = (size_t(8) << 20) / sizeof(TriangleSetup);
  return setups <= capacity && (capacity <= 4 * setups || capacity - setups <= slack);
}
}  // namespace

void SetupStore::release(Room& room) {
  large::release(room.data);
  room = Room{};
}

SetupStore::~SetupStore() {
  release(room_);
  release(next_);
}

SetupStore::SetupStore(SetupStore&& o) noexcept
    : room_(std::exchange(o.room_, Room{})), next_(std::exchange(o.next_, Room{})),
      used_(o.used_.exchange(0)) {}

SetupStore& SetupStore::operator=(SetupStore&& o) noexcept {
  if (this != &o) {
    release(room_);
    release(next_);
    room_ = std::exchange(o.room_, Room{});
    next_ = std::exchange(o.next_, Room{});
    used_.store(o.used_.exchange(0));
  }
  return *this;
}

void SetupStore::reset(size_t setups) {
  used_.store(0, std::memory_order_relaxed);
  if (next_.data) {
    release(room_);
    room_ = std::exchange(next_, Room{});
  }
  if (keeps(room_.capacity, setups)) return;
  release(room_);  // the contents are forgotten: nothing to copy
  if (setups > 0) room_ = allocate(setups);
}

void SetupStore::reserveForNext(size_t setups) {
  if (setups <= room_.capacity || setups <= next_.capacity) return;
  // Best effort: this frame is binned already, and a next frame that finds
  // no room keeps its setups per chunk.
  void* const data = large::allocateOrNull(setups * sizeof(TriangleSetup));
  if (!data) return;
  release(next_);
  next_ = Room{static_cast<TriangleSetup*>(data), setups};
}

TriangleSetup* SetupStore::claim(size_t n) {
  const size_t at = used_.fetch_add(n, std::memory_order_relaxed);
  if (at > room_.capacity || room_.capacity - at < n) return nullptr;
  return room_.data + at;
}

}  // namespace tessera::raster
