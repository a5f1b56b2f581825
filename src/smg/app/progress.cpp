#include "smg/app/progress.hpp"

#include <memory>
#include <utility>

namespace smg::app {

ProgressCallback with_timing(ProgressCallback callback, ProgressClock clock) {
  if (!callback) return {};
  struct Count {
    std::string task;
    std::int64_t base = 0;  // done when the clock started
    std::int64_t last = 0;  // done at the last event
    std::chrono::steady_clock::time_point start = {};
    bool started = false;
    bool after_phase = false;  // a phase began and its count's task is not known yet
  };
  auto count = std::make_shared<Count>();
  return [callback = std::move(callback), clock = std::move(clock), count](const ProgressEvent& given) {
    const auto now = clock();
    ProgressEvent e = given;
    if (e.phase) {  // the clock of the phase's first count starts now, with 0 steps done
      *count = {"", 0, 0, now, true, true};
      callback(e);
      return;
    }
    if (count->after_phase) {
      count->task = e.task;
      count->after_phase = false;
    } else if (!count->started || e.task != count->task || e.done < count->last) {
      // A count without its phase: its first step is the first measurement, so its rate is
      // that of the steps after it.
      *count = {e.task, e.done, e.done, now, true, false};
      callback(e);
      return;
    }
    count->last = e.done;
    const double elapsed = std::chrono::duration<double>(now - count->start).count();
    e.elapsed_seconds = elapsed;
    const std::int64_t steps = e.done - count->base;  // since the clock started
    if (steps > 0 && elapsed > 0) {
      e.steps_per_second = static_cast<double>(steps) / elapsed;
      if (e.total > 0 && e.done <= e.total)
        e.remaining_seconds = static_cast<double>(e.total - e.done) / *e.steps_per_second;
    }
    callback(e);
  };
}

}  // namespace smg::app
