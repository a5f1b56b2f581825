// smg.Scenario: a validated model read from TOML (a file or text; Python dicts become TOML
// text in python/smg/_toml.py, so that every input goes through the same reader and its
// messages). Per-user arrays are numpy views.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "bindings.hpp"
#include "smg/app/price.hpp"
#include "smg/demand_game/lifting.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/solution_table.hpp"

namespace smg::python {
namespace {

/// The chain's transition matrices as one (M, L, L) array, M = 1 or T − 1.
py::array_t<double> transitions(const RenewableChain& chain) {
  const auto& q = chain.transitions();
  const auto L = static_cast<py::ssize_t>(chain.levels());
  py::array_t<double> out({static_cast<py::ssize_t>(q.size()), L, L});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < a.shape(0); ++k)
    for (py::ssize_t i = 0; i < L; ++i)
      for (py::ssize_t j = 0; j < L; ++j) a(k, i, j) = q[k][i][j];
  return out;
}

}  // namespace

void bind_scenario(py::module_& m) {
  using S = Scenario;
  py::class_<S, std::shared_ptr<S>>(m, "Scenario",
                                    "A validated scenario (docs/scenario-format.md). Make one with smg.load_scenario, "
                                    "smg.parse_scenario or Scenario.from_dict.")
      .def_readonly("name", &S::name)
      .def_readonly("source", &S::source, "where it was read from, as messages name it")
      .def_readonly("source_sha256", &S::source_sha256, "SHA-256 (hex) of the TOML text it was read from")
      .def_property_readonly(
          "units",
          [](const S& s) {
            return py::dict(py::arg("energy") = s.units.energy, py::arg("money") = s.units.money,
                            py::arg("stage_length") = s.units.stage_length);
          },
          "[units]: energy, money, stage_length (\"\" where not given)")
      .def_property_readonly(
          "baseline_flat_price",
          [](const S& s) -> py::object {
            return s.baseline_flat_price ? py::cast(*s.baseline_flat_price) : py::none();
          },
          "[baseline] flat_price, or None (the revenue-neutral flat price)")
      .def_property_readonly("users", &S::users_count, "n, the number of users")
      .def_property_readonly(
          "stages", [](const S& s) { return s.chain.stages(); }, "T")
      .def_property_readonly(
          "levels", [](const S& s) { return s.chain.levels(); }, "L, the number of forecast-error levels")
      .def_property_readonly(
          "omega", [](const S& s) { return s.chain.level_values(); },
          "the forecast-error levels ω (the file's `levels`), in matrix order")
      .def_property_readonly("forecast",
                             [](const S& s) {
                               std::vector<double> f;
                               for (int t = 0; t < s.chain.stages(); ++t) f.push_back(s.chain.forecast(t));
                               return f;
                             })
      .def_property_readonly(
          "energy",
          [](const S& s) {
            py::array_t<double> e({s.chain.stages(), s.chain.levels()});
            auto a = e.mutable_unchecked<2>();
            for (int t = 0; t < s.chain.stages(); ++t)
              for (int l = 0; l < s.chain.levels(); ++l) a(t, l) = s.chain.energy(t, l);
            return e;
          },
          "e(t, level) = forecast + level, shape (stages, levels)")
      .def_property_readonly(
          "transition", [](const S& s) { return transitions(s.chain); },
          "the transition matrices, shape (1 or stages − 1, levels, levels)")
      .def_property_readonly(
          "initial", [](const S& s) { return s.chain.initial(); }, "p¹ over the levels")
      .def_property_readonly(
          "probability",
          [](const S& s) {
            const std::vector<double> reach = s.chain.reach_probabilities();
            py::array_t<double> p({s.chain.stages(), s.chain.levels()});
            std::copy(reach.begin(), reach.end(), p.mutable_data());
            return p;
          },
          "Pr(e^t = e), shape (stages, levels)")
      .def_property_readonly(
          "pricing", [](const S& s) { return pricing_rule_dict(s.pricing); },
          "the price rule: {alpha, beta, gamma1, gamma2} (study), else \"rule\" and its family's keys as [pricing]")
      .def_property_readonly("leader",
                             [](const S& s) -> py::object {
                               if (!s.leader) return py::none();
                               return py::dict(py::arg("unit_cost") = s.leader->unit_cost,
                                               py::arg("penalty") = s.leader->penalty,
                                               py::arg("target") = s.leader->target);
                             })
      .def_property_readonly("grid",
                             [](const S& s) -> py::object {
                               if (!s.grid) return py::none();
                               return py::dict(py::arg("alpha") = s.grid->alpha, py::arg("beta") = s.grid->beta);
                             })
      .def_property_readonly("solver",
                             [](const S& s) {
                               return py::dict(py::arg("method") = s.solver.method, py::arg("seed") = s.solver.seed,
                                               py::arg("tolerance") = s.solver.tolerance,
                                               py::arg("max_iterations") = s.solver.max_iterations);
                             })
      .def_property_readonly(
          "theta", [](py::object self) { return view(self, self.cast<const S&>().users.theta); },
          "θ_i per user (0 for a user with a utility table); a view, no copy")
      .def_property_readonly("dmin", [](py::object self) { return view(self, self.cast<const S&>().users.dmin); })
      .def_property_readonly("dmax", [](py::object self) { return view(self, self.cast<const S&>().users.dmax); })
      .def_property_readonly("bmax", [](py::object self) { return view(self, self.cast<const S&>().users.bmax); })
      .def_property_readonly("cmax", [](py::object self) { return view(self, self.cast<const S&>().users.cmax); })
      .def_property_readonly("initial_storage",
                             [](py::object self) { return view(self, self.cast<const S&>().users.initial_storage); })
      .def_property_readonly("has_storage", [](const S& s) { return has_storage(s.users); })
      .def(
          "with_pricing",
          [](const S& s, std::optional<double> alpha, std::optional<double> beta, std::optional<double> gamma1,
             std::optional<double> gamma2) {
            auto out = std::make_shared<S>(s);
            PricingRule& p = out->pricing;
            p.alpha = alpha.value_or(p.alpha);
            p.beta = beta.value_or(p.beta);
            p.gamma1 = gamma1.value_or(p.gamma1);
            p.gamma2 = gamma2.value_or(p.gamma2);
            p.validate();
            out->validate();
            return out;
          },
          py::kw_only(), py::arg("alpha") = py::none(), py::arg("beta") = py::none(), py::arg("gamma1") = py::none(),
          py::arg("gamma2") = py::none(),
          "A copy with other price-rule parameters (validated as the file's [pricing] would be).")
      .def(
          "without_storage", [](const S& s) { return std::make_shared<S>(app::without_storage(s)); },
          "A copy of the same users without their batteries, as smg.price(..., without_storage=True) prices them "
          "(smg.Error when no group has one).")
      .def("__repr__", [](const S& s) {
        std::string heading = scenario_heading(s);
        if (!heading.empty() && heading.back() == '\n') heading.pop_back();
        return fmt::format("<smg.Scenario {}>", heading);
      });

  m.def(
      "load_scenario",
      [](const std::filesystem::path& file) {
        py::gil_scoped_release release;
        return std::make_shared<S>(load_scenario(file));
      },
      py::arg("path"), "Reads, validates and builds the scenario in a TOML file (docs/scenario-format.md).");
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& source) {
        py::gil_scoped_release release;
        return std::make_shared<S>(parse_scenario(text, source));
      },
      py::arg("text"), py::arg("source") = "<string>",
      "The same from TOML text; `source` names it in messages (\"<string>:8: renewables.levels: ...\").");
}

}  // namespace smg::python
