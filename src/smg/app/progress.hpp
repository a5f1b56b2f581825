#pragma once
// How a job tells its caller how far it is: one callback for every job. The CLI draws it on
// stderr, Python hands it to the user's callback (which may raise to interrupt the job).

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace smg::app {

struct ProgressEvent {
  std::string task;             ///< "pricing grid point", "FP+MDP iteration", "FIP iteration", …
  std::int64_t done = 0;        ///< steps done
  std::int64_t total = 0;       ///< steps in all; 0 when unknown in advance (FIP)
  std::optional<double> value;  ///< a figure of the step, e.g. FIP's max ΔV
  bool phase = false;           ///< a new phase of the job begins; `task` says which
  std::string value_name = "";  ///< what `value` is, e.g. "best U"; "" for FIP's max ΔV
  // Filled by with_timing() below (0 and unset as the job sends the event):
  double elapsed_seconds = 0;                ///< since the count began (its phase, or its first step)
  std::optional<double> remaining_seconds = std::nullopt;  ///< estimate at the rate so far, when `total` is known
  std::optional<double> steps_per_second = std::nullopt;   ///< rate so far, once a step took measurable time
};

/// Called from the job's own thread, never from inside a parallel region. May throw to stop
/// the job; the exception reaches the job's caller unchanged.
using ProgressCallback = std::function<void(const ProgressEvent&)>;

/// The clock with_timing() reads; a test gives its own.
using ProgressClock = std::function<std::chrono::steady_clock::time_point()>;

/// `callback`, with every event's elapsed time, rate and remaining time filled in. A count
/// begins at a phase event, when the task changes, or when `done` falls (a new count of the
/// same task, e.g. the next point's iterations); its clock starts at that event, or at the
/// count's first step. remaining = elapsed·(total − done)/done, the rate so far; unset while
/// `total` is unknown (0) or no step is done. Empty callback: empty result.
ProgressCallback with_timing(ProgressCallback callback, ProgressClock clock = std::chrono::steady_clock::now);

}  // namespace smg::app
