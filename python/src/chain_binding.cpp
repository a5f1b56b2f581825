// smg.estimate_chain (app/chain_estimate.hpp): the renewable chain estimated from a measured
// time series, read from a CSV file or from CSV text (python/smg/_series.py writes numpy and
// pandas series as CSV text, so that every series goes through the same reader and checks).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "settings.hpp"
#include "smg/app/chain_estimate.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/chain_json.hpp"
#include "smg/results/metadata.hpp"

namespace smg::python {
namespace {

using R = app::ChainEstimateResult;

struct Chain {
  std::shared_ptr<const R> data;
};

const SettingsFields<app::ChainEstimateSettings>& chain_fields() {
  static const SettingsFields<app::ChainEstimateSettings> f = [] {
    SettingsFields<app::ChainEstimateSettings> g;
    g.SMG_SETTING("layout", layout)
        .SMG_SETTING("from", from)
        .SMG_SETTING("to", to)
        .SMG_SETTING("days", days)
        .SMG_SETTING("scale", scale)
        .SMG_SETTING("levels", levels)
        .SMG_SETTING("auto_levels", auto_levels)
        .SMG_SETTING("round_levels", round_levels)
        .SMG_SETTING("per_stage", per_stage)
        .SMG_SETTING("nonnegative", nonnegative)
        .SMG_SETTING("smoothing", smoothing)
        .SMG_SETTING("initial", initial)
        .SMG_SETTING("incomplete", incomplete)
        .SMG_SETTING("empty_rows", empty_rows);
    return g;
  }();
  return f;
}

/// A rows × columns table of numbers as a 2-D (or, nested once more, 3-D) array (a copy).
template <class T>
py::array_t<T> table(const std::vector<std::vector<T>>& rows) {
  const auto width = static_cast<py::ssize_t>(rows.empty() ? 0 : rows.front().size());
  py::array_t<T> out({static_cast<py::ssize_t>(rows.size()), width});
  auto a = out.template mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < a.shape(0); ++r)
    for (py::ssize_t c = 0; c < width; ++c) a(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  return out;
}

template <class T>
py::array_t<T> stack(const std::vector<std::vector<std::vector<T>>>& matrices) {
  const auto L = static_cast<py::ssize_t>(matrices.empty() ? 0 : matrices.front().size());
  py::array_t<T> out({static_cast<py::ssize_t>(matrices.size()), L, L});
  auto a = out.template mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < a.shape(0); ++k)
    for (py::ssize_t i = 0; i < L; ++i)
      for (py::ssize_t j = 0; j < L; ++j) a(k, i, j) = matrices[k][i][j];
  return out;
}

ChainEstimationReport report(const R& r) { return {r.series, r.replicates, r.estimate}; }

Chain estimate(TimeSeries series, const app::ChainEstimateSettings& settings) {
  return Chain{std::make_shared<const R>(app::estimate_chain(std::move(series), settings))};
}

std::string doc(const char* call, const char* what) {
  return fmt::format("{}, *, time_column, value_column, {})\n\n{}", call, chain_fields().signature(), what);
}

}  // namespace

void bind_chain(py::module_& m) {
  auto data = [](py::handle self) -> const R& { return *self.cast<const Chain&>().data; };
  py::class_<Chain>(m, "ChainEstimate",
                    "The renewable chain estimated from a time series (docs/renewable-chain.md), with its evidence.")
      .def_property_readonly("forecast", [data](py::handle self) { return data(self).estimate.forecast; })
      .def_property_readonly(
          "levels", [data](py::handle self) { return data(self).estimate.levels; }, "the error levels, in matrix order")
      .def_property_readonly(
          "transition", [data](py::handle self) { return stack(data(self).estimate.transition); },
          "q̂, shape (1 pooled or stages − 1, levels, levels)")
      .def_property_readonly(
          "counts", [data](py::handle self) { return stack(data(self).estimate.counts); },
          "the transition counts, shaped as `transition`")
      .def_property_readonly("initial", [data](py::handle self) { return data(self).estimate.initial; })
      .def_property_readonly("initial_counts", [data](py::handle self) { return data(self).estimate.initial_counts; })
      .def_property_readonly("auto_levels", [data](py::handle self) { return data(self).estimate.auto_levels; })
      .def_property_readonly("mean_absolute_deviation",
                             [data](py::handle self) { return data(self).estimate.mean_absolute_deviation; })
      .def_property_readonly("per_stage", [data](py::handle self) { return data(self).estimate.per_stage; })
      .def_property_readonly("smoothing", [data](py::handle self) { return data(self).estimate.smoothing; })
      .def_property_readonly(
          "filled_rows", [data](py::handle self) { return data(self).estimate.filled_rows; },
          "rows without observations set to stay: (matrix, level) indices, 0-based")
      .def_property_readonly(
          "replicates", [data](py::handle self) { return table(data(self).replicates.values); },
          "ζ[r][t], shape (replicates, stages), kWh × scale")
      .def_property_readonly(
          "deviations", [data](py::handle self) { return table(data(self).estimate.deviations); }, "ζ[r][t] − ê^t")
      .def_property_readonly(
          "level_index", [data](py::handle self) { return table(data(self).estimate.level_index); },
          "the level each deviation went to (0-based)")
      .def_property_readonly("replicate_labels",
                             [data](py::handle self) { return data(self).replicates.replicate_labels; })
      .def_property_readonly("stage_labels", [data](py::handle self) { return data(self).replicates.stage_labels; })
      .def_property_readonly("skipped",
                             [data](py::handle self) {
                               std::vector<std::pair<std::string, std::string>> out;
                               for (const SkippedItem& s : data(self).replicates.skipped)
                                 out.emplace_back(s.label, s.reason);
                               return out;
                             })
      .def_property_readonly("series",
                             [data](py::handle self) {
                               const R& r = data(self);
                               return py::dict(py::arg("source") = r.series.source, py::arg("rows") = r.series.rows(),
                                               py::arg("blanks") = r.series.blanks,
                                               py::arg("clipped_negatives") = r.series.clipped_negatives,
                                               py::arg("most_negative") = r.series.most_negative,
                                               py::arg("step_minutes") = r.replicates.step_minutes,
                                               py::arg("from") = r.replicates.from, py::arg("to") = r.replicates.to);
                             })
      .def_property_readonly(
          "renewables",
          [data](py::handle self) {
            const RenewableChain& c = data(self).chain;
            std::vector<double> forecast;
            for (int t = 0; t < c.stages(); ++t) forecast.push_back(c.forecast(t));
            py::dict d;
            d["forecast"] = forecast;
            d["levels"] = c.level_values();
            d["transition"] = c.shared_transition() ? py::cast(c.transitions().front()) : py::cast(c.transitions());
            d["initial"] = c.initial();
            return d;
          },
          "the chain as a scenario's [renewables] table (a dict for Scenario.from_dict)")
      .def("_frame_columns",
           [data](py::handle self) {
             const R& r = data(self);
             std::vector<std::string> replicate, stage;
             std::vector<double> value, deviation, level;
             for (int i = 0; i < r.replicates.replicates(); ++i)
               for (int t = 0; t < r.replicates.stages(); ++t) {
                 replicate.push_back(r.replicates.replicate_labels[i]);
                 stage.push_back(r.replicates.stage_labels[t]);
                 value.push_back(r.replicates.values[i][t]);
                 deviation.push_back(r.estimate.deviations[i][t]);
                 level.push_back(r.estimate.levels[r.estimate.level_index[i][t]]);
               }
             return py::dict(py::arg("replicate") = replicate, py::arg("stage") = stage,
                             py::arg("value") = py::array(py::cast(value)),
                             py::arg("deviation") = py::array(py::cast(deviation)),
                             py::arg("level") = py::array(py::cast(level)));
           })
      .def(
          "to_toml", [data](py::handle self) { return chain_toml(report(data(self))); },
          "The [renewables] table to paste into a scenario file (smg chain estimate --format toml).")
      .def(
          "save",
          [data](py::handle self, const std::filesystem::path& file, const std::string& format) {
            const R& r = data(self);
            if (format != "json" && format != "toml" && format != "table")
              throw py::value_error(fmt::format("format: \"{}\" is not known, must be toml, json or table", format));
            check_output_file(file, r.series.source);  // not the CSV it was estimated from
            // Streamed, as smg chain estimate --out writes it (results/chain_json.hpp).
            write_file_atomically(file, [&](std::ostream& out) {
              if (format == "json") {
                write_chain_json(out, report(r), version_metadata());
                out << '\n';
              } else if (format == "toml") {
                write_chain_toml(out, report(r));
              } else {
                write_chain_table(out, report(r));
              }
            });
          },
          py::arg("path"), py::arg("format") = "toml",
          "Writes what smg chain estimate --format FORMAT --out PATH writes (toml, json or table).")
      .def("__str__", [data](py::handle self) { return chain_table(report(data(self))); })
      .def("__repr__", [data](py::handle self) {
        const R& r = data(self);
        return fmt::format("<smg.ChainEstimate {} replicates x {} stages, {} levels from {}>",
                           r.replicates.replicates(), r.replicates.stages(), r.estimate.levels.size(), r.series.source);
      });

  static const std::string file_doc = doc("_estimate_chain_file(path", "From a CSV file (smg.estimate_chain).");
  m.def(
      "_estimate_chain_file",
      [](const std::filesystem::path& file, const std::string& time_column, const std::string& value_column,
         const py::kwargs& kwargs) {
        const app::ChainEstimateSettings settings = chain_fields().from_kwargs(kwargs, "estimate_chain");
        settings.validate();
        py::gil_scoped_release release;
        return estimate(read_time_series(file, {time_column, value_column}), settings);
      },
      py::arg("path"), py::kw_only(), py::arg("time_column"), py::arg("value_column"), file_doc.c_str());
  static const std::string text_doc =
      doc("_estimate_chain_text(text, source", "From CSV text; `source` names it in messages (smg.estimate_chain).");
  m.def(
      "_estimate_chain_text",
      [](const std::string& text, const std::string& source, const std::string& time_column,
         const std::string& value_column, const py::kwargs& kwargs) {
        const app::ChainEstimateSettings settings = chain_fields().from_kwargs(kwargs, "estimate_chain");
        settings.validate();
        py::gil_scoped_release release;
        return estimate(parse_time_series(text, source, {time_column, value_column}), settings);
      },
      py::arg("text"), py::arg("source"), py::kw_only(), py::arg("time_column"), py::arg("value_column"),
      text_doc.c_str());
  m.attr("_estimate_chain_settings") = chain_fields().signature();
}

}  // namespace smg::python
