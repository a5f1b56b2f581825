#pragma once
// A stream buffer that notes the heap in use (glibc's mallinfo2: the arena's chunks and the
// large blocks mapped on their own) each time its 64 KiB fill:
// the tests that a long document is streamed, not built in memory, write it into one and
// compare the heap's growth with the bytes written. glibc's counters see only glibc's heap
// (under AddressSanitizer they stay still: scripts/test.sh leaves those tests to the Release
// build).

// SMG_GLIBC_HEAP: 1 where glibc's counters see the heap (glibc, no AddressSanitizer), else 0;
// the heap tests run only there.
#if defined(__SANITIZE_ADDRESS__)
#define SMG_GLIBC_HEAP 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SMG_GLIBC_HEAP 0
#endif
#endif
#if !defined(SMG_GLIBC_HEAP) && defined(__GLIBC__)
#define SMG_GLIBC_HEAP 1
#endif

#ifdef __GLIBC__
#include <malloc.h>

#include <algorithm>
#include <cstddef>
#include <streambuf>
#include <vector>

namespace smg::testing {

class HeapWatch : public std::streambuf {
 public:
  HeapWatch() : buffer_(1 << 16), baseline_(in_use()) { setp(buffer_.data(), buffer_.data() + buffer_.size()); }
  /// Bytes written, and the largest growth of the heap over its size when the watch began.
  std::size_t written() const { return written_ + static_cast<std::size_t>(pptr() - pbase()); }
  std::size_t growth() const { return peak_ > baseline_ ? peak_ - baseline_ : 0; }

 protected:
  int overflow(int c) override {
    peak_ = std::max(peak_, in_use());
    written_ += static_cast<std::size_t>(pptr() - pbase());
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    if (c != traits_type::eof()) *pptr() = static_cast<char>(c), pbump(1);
    return traits_type::not_eof(c);
  }

 private:
  // The arena's chunks in use and the large ones glibc maps on their own (a long string).
  static std::size_t in_use() {
    const struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
  }
  std::vector<char> buffer_;
  std::size_t baseline_, peak_ = 0, written_ = 0;
};

}  // namespace smg::testing
#endif
