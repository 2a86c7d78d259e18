// Plane<T>: one image-sized array of a G-buffer or image channel.
//
// Memory is cache-line aligned and comes from the large-buffer allocator
// (core/huge_pages.h): transparent huge pages, 2 MiB aligned for a plane of
// its own mapping, first touched in parallel on the caller's oneTBB arena.
// On the virtual machines we measure on, faulting a fresh 1080p G-buffer in
// 4 KiB pages on one thread took 0.5-0.7 s, more than the whole
// rasterization; huge pages fault 512x less often. Fresh memory is zero, so
// a plane sized to zeros is only touched, never cleared a second time.
#pragma once

#include <cstddef>
#include <cstring>
#include <utility>

namespace tessera {

namespace detail {
struct PlaneMemory {
  void* data = nullptr;
  bool zeroed = false;  // fresh from the kernel: every byte zero
};
// At least `bytes` (> 0), not yet touched.
PlaneMemory allocatePlane(size_t bytes);
void freePlane(void* p);
// Fills count elements of size elem_size at dst with the value at src, in
// parallel when large (inside the caller's oneTBB arena). On zeroed memory
// a value of zero bytes is not written, only first touched; a fill of fresh
// memory counts as first-touch time.
void fillPlane(void* dst, const void* src, size_t elem_size, size_t count, bool fresh,
               bool zeroed);
// First touches fresh memory (in parallel when large), for a pass that then
// writes every element.
void touchPlane(void* dst, size_t bytes, bool zeroed);
void copyPlane(void* dst, const void* src, size_t bytes);
}  // namespace detail

template <class T>
class Plane {
 public:
  Plane() = default;
  Plane(size_t n, T value) { assign(n, value); }
  Plane(const Plane& o) { *this = o; }
  Plane& operator=(const Plane& o) {
    if (this != &o) {
      (void)reallocate(o.size_);
      detail::copyPlane(data_, o.data_, size_ * sizeof(T));
    }
    return *this;
  }
  Plane(Plane&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)) {}
  Plane& operator=(Plane&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    return *this;
  }
  ~Plane() { detail::freePlane(data_); }

  // Sizes the plane to n elements, all equal to value.
  void assign(size_t n, T value) {
    const detail::PlaneMemory fresh = reallocate(n);
    detail::fillPlane(data_, &value, sizeof(T), n, fresh.data != nullptr, fresh.zeroed);
  }
  // Sizes the plane to n elements left unset, for a pass that writes every
  // one (fresh memory is first touched here, in parallel).
  void resizeUninitialized(size_t n) {
    const detail::PlaneMemory fresh = reallocate(n);
    if (fresh.data) detail::touchPlane(data_, n * sizeof(T), fresh.zeroed);
  }
  // As resizeUninitialized, but fresh memory is not first touched here: the
  // pass that writes it faults each page in where it first writes, and a
  // page it never writes stays unmapped (reading it gives zeros). Returns
  // whether every element now has all bits zero (fresh memory from the
  // kernel); false when the size was kept or the memory was reused.
  bool resizeUntouched(size_t n) {
    const detail::PlaneMemory fresh = reallocate(n);
    return fresh.data != nullptr && fresh.zeroed;
  }
  void clear() { reallocate(0); }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  // The new memory when the size changed (data null when it did not, or n is 0).
  detail::PlaneMemory reallocate(size_t n) {
    if (n == size_) return {};
    detail::freePlane(data_);
    data_ = nullptr;
    size_ = 0;
    if (n == 0) return {};
    const detail::PlaneMemory m = detail::allocatePlane(n * sizeof(T));
    data_ = static_cast<T*>(m.data);
    size_ = n;
    return m;
  }

  T* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace tessera
