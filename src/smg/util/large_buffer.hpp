#pragma once
// Uninitialised storage for large arrays of trivial values that the caller writes in full
// (profiles, per-user values). Unlike std::vector it does not zero-fill, and above 2 MiB
// it asks for transparent huge pages (madvise(MADV_HUGEPAGE) on a 2 MiB-aligned mapping):
// touching a fresh page is the dominant cost of filling such arrays, and a huge page
// replaces 512 small-page faults by one.

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <span>
#include <type_traits>
#include <utility>

namespace smg {

namespace detail {
/// `bytes` of uninitialised memory, 64-byte aligned (2 MiB aligned on huge pages when
/// large); throws std::bad_alloc. Release with release_large(pointer, bytes).
void* allocate_large(std::size_t bytes);
void release_large(void* pointer, std::size_t bytes) noexcept;
}  // namespace detail

template <class T>
class LargeBuffer {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  LargeBuffer() = default;
  /// `size` elements, not initialised.
  explicit LargeBuffer(std::size_t size)
      : data_(size ? static_cast<T*>(detail::allocate_large(size * sizeof(T))) : nullptr), size_(size) {}
  LargeBuffer(const LargeBuffer& other) : LargeBuffer(other.size_) {
    if (size_) std::memcpy(data_, other.data_, size_ * sizeof(T));
  }
  LargeBuffer(LargeBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}
  LargeBuffer& operator=(LargeBuffer other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    return *this;
  }
  ~LargeBuffer() {
    if (data_) detail::release_large(data_, size_ * sizeof(T));
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](std::size_t k) { return data_[k]; }
  const T& operator[](std::size_t k) const { return data_[k]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  bool operator==(const LargeBuffer& other) const {
    return size_ == other.size_ && std::equal(data_, data_ + size_, other.data_);
  }
  operator std::span<T>() { return {data_, size_}; }
  operator std::span<const T>() const { return {data_, size_}; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace smg
