#pragma once
// A job's progress (app::ProgressCallback) seen from Python while the job runs without the
// GIL: it checks for signals (Ctrl-C) at least every 50 ms of progress and hands each event to
// the user's callback, if any. A KeyboardInterrupt, or an exception the callback raises, is
// thrown out of the job (which stops at once) and re-raised in Python unchanged.

#include <pybind11/pybind11.h>

#include <chrono>
#include <memory>

#include "smg/app/progress.hpp"

namespace smg::python {

namespace py = pybind11;

class ProgressBridge {
 public:
  /// `callback`: None or a callable taking an smg.ProgressEvent. Construct it with the GIL
  /// held, and let it die with the GIL held (after the job).
  explicit ProgressBridge(py::object callback);

  /// The callback to hand to the job. Each copy shares this bridge's state.
  app::ProgressCallback callback() const;

 private:
  struct State {
    py::object user;
    std::chrono::steady_clock::time_point last_check;
  };
  std::shared_ptr<State> state_;
};

}  // namespace smg::python

namespace smg::python {

/// Runs `job(callback)` without the GIL, `callback` reporting to `progress` (None or a
/// callable) and checking for Ctrl-C. Returns what the job returns; its exceptions (and the
/// callback's) propagate with the GIL held again.
template <class Job>
auto run_job(py::object progress, Job job) {
  const ProgressBridge bridge(std::move(progress));
  const app::ProgressCallback callback = bridge.callback();
  py::gil_scoped_release release;
  return job(callback);
}

}  // namespace smg::python
