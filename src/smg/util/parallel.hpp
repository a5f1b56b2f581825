#pragma once
// OpenMP helpers. Loops run in parallel only above this much work (elements): below it a
// parallel region costs more than it saves, and far more when the cores are shared.
//
// No exception may leave an OpenMP region (it would end the process): a loop body that can
// throw (it allocates, or calls code that validates) runs inside ParallelErrors::run, which
// keeps the first exception, skips the remaining iterations, and rethrows it after the
// region. Declarations at the top of a region must not throw (empty containers; allocate
// inside the body), since a thread that left the region early would leave the others
// waiting at the worksharing loop's barrier.

#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>

namespace smg {

inline constexpr std::size_t kParallelThreshold = std::size_t{1} << 15;

class ParallelErrors {
 public:
  /// Runs `body` unless an earlier call failed; keeps the first exception it throws.
  template <class Body>
  void run(Body&& body) noexcept {
    if (failed_.load(std::memory_order_relaxed)) return;
    try {
      body();
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!first_) first_ = std::current_exception();
      failed_.store(true, std::memory_order_relaxed);
    }
  }
  /// After the region: throws the first exception, if any.
  void rethrow() {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  std::atomic<bool> failed_{false};
  std::mutex mutex_;
  std::exception_ptr first_;
};

}  // namespace smg
