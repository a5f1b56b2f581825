// smg.plan_report and smg.run_report (app/report.hpp): which jobs `smg report` runs on a
// scenario, and their results, computed by the same calls as the commands.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "progress.hpp"
#include "settings.hpp"
#include "smg/app/report.hpp"
#include "smg/results/demand_response_files.hpp"
#include "smg/results/metadata.hpp"

namespace smg::python {
namespace {

const SettingsFields<app::ReportSettings>& report_fields() {
  static const SettingsFields<app::ReportSettings> f = [] {
    SettingsFields<app::ReportSettings> g;
    g.options(app::report_options());
    g.SMG_SETTING("theta_stage", theta_stage)
        .SMG_SETTING("theta_omega", theta_omega)
        .SMG_SETTING("storage_comparison", storage_comparison);
    return g;
  }();
  return f;
}

py::dict plan_dict(const app::ReportPlan& p) {
  py::dict d;
  d["g2"] = p.g2;
  d["g2_refusal"] = p.g2_refusal;
  d["fip"] = p.fip;
  d["pricing"] = p.pricing;
  d["learn"] = p.learn;
  d["storage_comparison"] = p.storage_comparison;
  d["theta_figure"] = p.theta_figure;
  d["theta_t"] = p.theta_t;
  d["theta_level"] = p.theta_level;
  d["seed"] = p.seed;
  d["users"] = p.users;
  d["fip_max_users"] = p.fip_max_users;
  return d;
}

struct Report {
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const app::ReportResults> data;
};

}  // namespace

void bind_report(py::module_& m) {
  static const std::string plan_doc = fmt::format(
      "plan_report(scenario, *, {})\n\nWhich jobs `smg report` runs on the scenario (app/report.hpp), as a dict: "
      "g2 (and g2_refusal, why not), fip, pricing, learn, storage_comparison (pricing without the batteries too), "
      "the θ figure's stage game (0-based), the seed.{}",
      report_fields().signature(), report_fields().parameters());
  {
    py::options options;  // the docstring's first line is the signature with the settings
    options.disable_function_signatures();
    m.def(
        "plan_report",
        [](const Scenario& scenario, const py::kwargs& kwargs) {
          return plan_dict(app::plan_report(scenario, report_fields().from_kwargs(kwargs, "plan_report")));
        },
        py::arg("scenario"), plan_doc.c_str());
  }

  py::class_<Report>(m, "ReportResults", "The jobs of `smg report`, run by the commands' calls.")
      .def_property_readonly("plan", [](const Report& r) { return plan_dict(r.data->plan); })
      .def_property_readonly("equilibrium",
                             [](const Report& r) -> py::object {
                               if (!r.data->equilibrium) return py::none();
                               return make_solution(
                                   r.scenario,
                                   std::shared_ptr<const DemandGameSolution>(r.data, &r.data->equilibrium->solution),
                                   r.data->equilibrium->options);
                             })
      .def_property_readonly(
          "fip",
          [](const Report& r) -> py::object {
            if (!r.data->fip) return py::none();
            return make_solution(r.scenario, std::shared_ptr<const DemandGameSolution>(r.data, &r.data->fip->solution),
                                 r.data->fip->options);
          })
      .def_property_readonly(
          "pricing",
          [](const Report& r) -> py::object {
            if (!r.data->pricing) return py::none();
            return py::cast(Pricing{r.scenario, std::shared_ptr<const app::PriceResult>(r.data, &*r.data->pricing)});
          })
      .def_property_readonly(
          "pricing_without_storage",
          [](const Report& r) -> py::object {
            if (!r.data->pricing_without_storage) return py::none();
            return py::cast(Pricing{
                r.scenario, std::shared_ptr<const app::PriceResult>(r.data, &*r.data->pricing_without_storage)});
          },
          "the same grid for the users without batteries (smg.price(..., without_storage=True)), or None")
      .def_property_readonly(
          "indicators",
          [](const Report& r) {
            py::list out;
            for (const app::TariffIndicators& t : r.data->indicators)
              out.append(indicators_dict(t));
            return out;
          },
          "the demand-response indicators of every tariff solved, as demand_response/indicators.json's `tariffs`")
      .def_property_readonly(
          "flat_price",
          [](const Report& r) -> py::object {
            const auto& d = r.data->demand_response;
            if (!d) return py::none();
            return py::dict(py::arg("value") = d->flat_price,
                            py::arg("rule") = d->flat_price_given ? "scenario" : "revenue-neutral");
          },
          "indicators.json's flat_price (value, rule), or None")
      .def(
          "save_demand_response",
          [](const Report& r, const std::filesystem::path& dir) {
            py::gil_scoped_release release;
            write_demand_response_files(dir, r.data->indicators,
                                        r.data->demand_response ? &*r.data->demand_response : nullptr,
                                        metadata_json(*r.scenario, Json::object()));
          },
          py::arg("dir"),
          "Writes the report's demand_response/ files into `dir` (indicators.json, load_curves.csv, "
          "demand_curve.csv), the numbers of `smg report`; its metadata without the report's options.")
      .def_property_readonly("learning", [](const Report& r) -> py::object {
        if (!r.data->learning) return py::none();
        return py::cast(Learning{r.scenario, std::shared_ptr<const app::LearnResult>(r.data, &*r.data->learning)});
      });

  static const std::string run_doc = fmt::format(
      "run_report(scenario, *, progress=None, {})\n\nRuns the jobs plan_report names, as `smg report` does, → "
      "smg.ReportResults (equilibrium, fip, pricing, pricing_without_storage, learning; None where not run). Save each "
      "with its save(dir).{}",
      report_fields().signature(), report_fields().parameters());
  {
    py::options options;  // the docstring's first line is the signature with the settings
    options.disable_function_signatures();
    m.def(
        "run_report",
        [](std::shared_ptr<const Scenario> scenario, py::object progress, const py::kwargs& kwargs) {
          const app::ReportSettings settings = report_fields().from_kwargs(kwargs, "run_report");
          auto r = std::make_shared<const app::ReportResults>(run_job(
              std::move(progress),
              [&](const app::ProgressCallback& callback) { return app::run_report(*scenario, settings, callback); }));
          return Report{scenario, std::move(r)};
        },
        py::arg("scenario"), py::kw_only(), py::arg("progress") = py::none(), run_doc.c_str());
  }
}

}  // namespace smg::python
