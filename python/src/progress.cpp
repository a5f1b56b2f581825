#include "progress.hpp"

#include <string>

#include <fmt/format.h>

#include <pybind11/stl.h>

#include "bindings.hpp"

namespace smg::python {

namespace {
/// Without a user callback, signals are checked at most this often (the GIL costs little, but
/// FIP calls back after every iteration).
constexpr std::chrono::milliseconds kSignalInterval{50};
}  // namespace

ProgressBridge::ProgressBridge(py::object callback) : state_(std::make_shared<State>()) {
  if (!callback.is_none() && !PyCallable_Check(callback.ptr()))
    throw py::type_error("progress: must be a callable taking an smg.ProgressEvent, or None");
  state_->user = std::move(callback);
  state_->last_check = std::chrono::steady_clock::now();
}

app::ProgressCallback ProgressBridge::callback() const {
  return app::with_timing([state = state_](const app::ProgressEvent& event) {
    const auto now = std::chrono::steady_clock::now();
    const bool user = !state->user.is_none();
    if (!user && now - state->last_check < kSignalInterval) return;
    state->last_check = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (user) state->user(event);
  });
}

void bind_progress(py::module_& m) {
  py::class_<app::ProgressEvent>(m, "ProgressEvent",
                                 "How far a job is, as handed to a `progress=` callback (app/progress.hpp).")
      .def_readonly("task", &app::ProgressEvent::task,
                    "what is counted: \"pricing grid point\", \"FP+MDP iteration\", \"FIP iteration\", ...")
      .def_readonly("done", &app::ProgressEvent::done, "steps done")
      .def_readonly("total", &app::ProgressEvent::total, "steps in all; 0 when unknown in advance (FIP)")
      .def_readonly("value", &app::ProgressEvent::value, "a figure of the step (FIP's max dV), or None")
      .def_readonly("phase", &app::ProgressEvent::phase, "True when a new phase of the job begins (see `task`)")
      .def_readonly("elapsed_seconds", &app::ProgressEvent::elapsed_seconds,
                    "seconds since this count began (its phase, or its first step)")
      .def_readonly("steps_per_second", &app::ProgressEvent::steps_per_second,
                    "the rate so far, or None before a step took measurable time")
      .def_readonly("remaining_seconds", &app::ProgressEvent::remaining_seconds,
                    "estimated seconds left at the rate so far, or None (total unknown, no rate yet)")
      .def("__repr__", [](const app::ProgressEvent& e) {
        return fmt::format("ProgressEvent(task={}, done={}, total={}{}{})",
                           py::repr(py::str(e.task)).cast<std::string>(), e.done, e.total,
                           e.value ? fmt::format(", value={}", *e.value) : "", e.phase ? ", phase=True" : "");
      });
}

}  // namespace smg::python
