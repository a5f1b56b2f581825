#pragma once
// How often a long run saves its journal (issue 24: long runs keep their work): a save is due
// when the time since the last one is at least ten times what that one took, so that saving
// costs at most about a tenth of the run. The first save is due at once.

#include <chrono>

namespace smg {

class SaveThrottle {
 public:
  using Clock = std::chrono::steady_clock;

  /// Whether a save is due now.
  bool due() const { return std::chrono::duration<double>(Clock::now() - last_).count() >= 10 * took_; }
  /// Runs `save` and times it: the next is due after ten times as long.
  template <class Save>
  void save(Save&& save) {
    const Clock::time_point start = Clock::now();
    save();
    last_ = Clock::now();
    took_ = std::chrono::duration<double>(last_ - start).count();
  }

 private:
  Clock::time_point last_ = Clock::now();
  double took_ = 0;  ///< seconds the last save took
};

}  // namespace smg
