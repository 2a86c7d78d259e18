// Plane<T>: one image-sized array of a G-buffer or image channel.
//
// Memory is cache-line aligned, and planes of 2 MiB or more are aligned to
// 2 MiB and marked for transparent huge pages, then first touched in
// parallel. On the virtual machines we measure on, faulting a fresh 1080p
// G-buffer in 4 KiB pages on one thread took 0.3-0.5 s, more than the whole
// rasterization; huge pages fault 512x less often, and two threads fault
// twice as fast.
#pragma once

#include <cstddef>
#include <cstring>
#include <utility>

namespace tessera {

namespace detail {
void* allocatePlane(size_t bytes);
void freePlane(void* p);
// Fills count elements of size elem_size at dst with the value at src, in
// parallel when large (inside the caller's oneTBB arena).
void fillPlane(void* dst, const void* src, size_t elem_size, size_t count);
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
      reallocate(o.size_);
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
    reallocate(n);
    detail::fillPlane(data_, &value, sizeof(T), n);
  }
  // Sizes the plane to n elements left unset, for a pass that writes every one.
  void resizeUninitialized(size_t n) { reallocate(n); }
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
  void reallocate(size_t n) {
    if (n == size_) return;
    detail::freePlane(data_);
    data_ = n ? static_cast<T*>(detail::allocatePlane(n * sizeof(T))) : nullptr;
    size_ = n;
  }

  T* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace tessera
