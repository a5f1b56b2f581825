#include "smg/util/large_buffer.hpp"

#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace smg::detail {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Small buffers come from malloc; large ones are mappings with one spare huge page, so
// that the usable range starts on a 2 MiB boundary (THP maps only aligned 2 MiB ranges).
// The offset of the usable range within the mapping is kept in the 64 bytes before it.
constexpr std::size_t kHeader = 64;

}  // namespace

void* allocate_large(std::size_t bytes) {
  if (bytes < kHugePage) {
    void* p = std::aligned_alloc(kHeader, (bytes + kHeader - 1) / kHeader * kHeader);
    if (!p) throw std::bad_alloc();
    return p;
  }
  if (bytes > SIZE_MAX - 2 * kHugePage) throw std::bad_alloc();
  const std::size_t mapped = bytes + kHugePage + kHeader;
  void* base = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (base == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(base);
  const std::uintptr_t usable = (start + kHeader + kHugePage - 1) & ~(kHugePage - 1);
  // Advice only: where THP is off the mapping stays on small pages.
  madvise(reinterpret_cast<void*>(usable), bytes / kHugePage * kHugePage, MADV_HUGEPAGE);
  *reinterpret_cast<std::uintptr_t*>(usable - kHeader) = usable - start;
  return reinterpret_cast<void*>(usable);
}

void release_large(void* pointer, std::size_t bytes) noexcept {
  if (bytes < kHugePage) {
    std::free(pointer);
    return;
  }
  const auto usable = reinterpret_cast<std::uintptr_t>(pointer);
  const std::uintptr_t offset = *reinterpret_cast<const std::uintptr_t*>(usable - kHeader);
  munmap(reinterpret_cast<void*>(usable - offset), bytes + kHugePage + kHeader);
}

}  // namespace smg::detail
