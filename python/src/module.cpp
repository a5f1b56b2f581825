// The compiled part of the Python package `smg` (python/smg/): the app layer's jobs with
// their settings as keyword arguments, results with numpy views, and smg's error types.
#include "bindings.hpp"
#include "smg/app/field_names.hpp"
#include "smg/util/error.hpp"
#include "smg/version.hpp"

namespace smg::python {

void bind_errors(py::module_& m) {
  // Bad input is a ValueError; a bad job setting is one too and names its field; a bug is not.
  // The types live as long as the interpreter (held by the module; these handles are never
  // released, so nothing touches Python after it has finalised).
  static const py::handle error = py::exception<Error>(m, "Error", PyExc_ValueError).release();
  static const py::handle settings_error = py::exception<SettingsError>(m, "SettingsError", error).release();
  static const py::handle internal_error =
      py::exception<InternalError>(m, "InternalError", PyExc_RuntimeError).release();
  error.attr("__doc__") = "Bad input: a scenario, a file, a series or a setting that smg cannot use (a ValueError).";
  settings_error.attr("__doc__") =
      "A job setting that is not allowed; `field` is the settings field (the keyword without '=').";
  internal_error.attr("__doc__") = "A broken internal invariant: a bug in smg, not a problem of the input.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InternalError& e) {
      PyErr_SetString(internal_error.ptr(), e.what());
    } catch (const SettingsError& e) {
      py::object exc = settings_error(app::describe(e, app::FieldStyle::Keyword));
      exc.attr("field") = e.key();
      PyErr_SetObject(settings_error.ptr(), exc.ptr());
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), app::describe(e, app::FieldStyle::Keyword).c_str());
    }
  });
}

}  // namespace smg::python

PYBIND11_MODULE(_smg, m) {
  using namespace smg::python;
  m.doc() = "smg's library: Stackelberg Markov games for real-time electricity pricing (see docs/python.md).";
  m.attr("__version__") = smg::version();
  m.attr("version_string") = smg::version_string();
  bind_errors(m);
  bind_progress(m);
  bind_scenario(m);
  bind_demand_game(m);
  bind_storage_game(m);
  bind_price(m);
  bind_chain(m);
  bind_report(m);
}
