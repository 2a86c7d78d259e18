// LargeArray<T>: a std::vector-like array of trivially copyable T whose
// storage comes from the large-buffer allocator (core/huge_pages.h): huge
// pages, first touched when allocated (in parallel when large), memory the
// kernel gave zeroed never cleared again. For the per-frame arrays a
// Renderer keeps from frame to frame (vertex stage, bins, light lists):
// like a vector it keeps its capacity through clear() and resize(), so a
// steady frame allocates nothing.
//
// Unlike std::vector, resizeForOverwrite(n) leaves new elements unset (for
// a pass that writes every one), and resize(n) value-initialises only what
// is not known to be zero already.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <type_traits>
#include <utility>

#include "core/huge_pages.h"

namespace tessera {

template <class T>
class LargeArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "LargeArray holds plain data");

 public:
  using value_type = T;
  using iterator = T*;
  using const_iterator = const T*;
  using size_type = size_t;

  LargeArray() = default;
  // Accounting::Scratch for a thread's scratch kept from frame to frame
  // (core/huge_pages.h): not counted in the allocator's counters.
  explicit LargeArray(large::Accounting accounting) : accounting_(accounting) {}
  explicit LargeArray(size_t n) { resize(n); }
  LargeArray(size_t n, const T& value) { assign(n, value); }
  LargeArray(std::initializer_list<T> values) {
    reserve(values.size());
    for (const T& v : values) push_back(v);
  }
  LargeArray(const LargeArray& o) { *this = o; }
  LargeArray& operator=(const LargeArray& o) {
    if (this != &o) {
      resizeForOverwrite(o.size_);
      if (o.size_) std::memcpy(data_, o.data_, o.size_ * sizeof(T));
    }
    return *this;
  }
  LargeArray(LargeArray&& o) noexcept { swap(o); }
  LargeArray& operator=(LargeArray&& o) noexcept {
    swap(o);
    return *this;
  }
  ~LargeArray() { large::release(data_); }

  void swap(LargeArray& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
    std::swap(zero_from_, o.zero_from_);
  }

  size_t size() const { return size_; }
  size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T& back() { return data_[size_ - 1]; }
  const T& back() const { return data_[size_ - 1]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

  // Takes over n elements at `data`, a block of large::allocate (or
  // allocateOrNull) of at least n elements: what a C library handed back
  // from the allocator's hooks, kept without a copy.
  void adopt(T* data, size_t n) {
    large::release(data_);
    data_ = data;
    size_ = capacity_ = n;
    zero_from_ = n;  // its contents are the library's
  }

  // Keeps the capacity.
  void clear() { size_ = 0; }

  // Room for n elements, keeping the contents.
  void reserve(size_t n) {
    if (n > capacity_) grow(n);
  }

  // n elements; new ones unset (their memory is touched): the caller writes them.
  void resizeForOverwrite(size_t n) {
    reserve(n);
    setSize(n);
  }

  // n elements; new ones value-initialised (T{}), except where the memory
  // is zero already.
  void resize(size_t n) {
    reserve(n);
    if (n > size_) {
      const size_t written = std::min(n, zero_from_);
      if (zeroIsValueInit()) {
        if (written > size_) std::memset(static_cast<void*>(data_ + size_), 0, (written - size_) * sizeof(T));
      } else {
        std::fill(data_ + size_, data_ + n, T{});
      }
    }
    setSize(n);
  }

  void assign(size_t n, const T& value) {
    reserve(n);
    if (isZero(value) && zeroIsValueInit()) {
      const size_t written = std::min(n, zero_from_);
      if (written) std::memset(static_cast<void*>(data_), 0, written * sizeof(T));
    } else {
      std::fill(data_, data_ + n, value);
    }
    setSize(n);
  }

  void push_back(const T& value) {
    if (size_ == capacity_) grow(std::max<size_t>(2 * capacity_, 16));
    data_[size_] = value;
    setSize(size_ + 1);
  }

  friend bool operator==(const LargeArray& a, const LargeArray& b) {
    return a.size_ == b.size_ && std::equal(a.begin(), a.end(), b.begin());
  }

 private:
  static bool isZero(const T& v) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    return std::all_of(bytes, bytes + sizeof(T), [](unsigned char c) { return c == 0; });
  }
  static bool zeroIsValueInit() {
    static const bool zero = isZero(T{});
    return zero;
  }

  void setSize(size_t n) {
    size_ = n;
    zero_from_ = std::max(zero_from_, n);  // what the caller may write from now on
  }

  void grow(size_t n) {
    const large::Block b = large::allocate(n * sizeof(T), true, accounting_);
    T* const fresh = static_cast<T*>(b.data);
    if (size_) std::memcpy(static_cast<void*>(fresh), data_, size_ * sizeof(T));
    large::release(data_);
    data_ = fresh;
    capacity_ = b.bytes / sizeof(T);
    // Elements past the old contents are zero only in memory the kernel zeroed.
    zero_from_ = b.zeroed ? size_ : capacity_;
  }

  T* data_ = nullptr;
  size_t size_ = 0, capacity_ = 0;
  // Elements at and past this index are known to be zero bytes (never
  // handed to the caller since the kernel zeroed them).
  size_t zero_from_ = 0;
  large::Accounting accounting_ = large::Accounting::Frame;  // each array's own: not swapped
};

}  // namespace tessera
