#pragma once
// How a job tells its caller how far it is: one callback for every job. The CLI draws it on
// stderr, Python hands it to the user's callback (which may raise to interrupt the job).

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
};

/// Called from the job's own thread, never from inside a parallel region. May throw to stop
/// the job; the exception reaches the job's caller unchanged.
using ProgressCallback = std::function<void(const ProgressEvent&)>;

}  // namespace smg::app
