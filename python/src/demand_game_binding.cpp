// smg.solve (app/solve.hpp) and its result smg.Solution: an equilibrium of the demand game G2
// with its certificate (demands and values are numpy views).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "bindings.hpp"
#include "progress.hpp"
#include "settings.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/solution_files.hpp"

namespace smg::python {
namespace {

const SettingsFields<app::SolveSettings>& solve_fields() {
  static const SettingsFields<app::SolveSettings> f = lower_level_fields<app::SolveSettings>();
  return f;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One number per stage game as a (stages, levels) array (a copy: T·L values).
template <class Field>
py::array_t<double> per_stage(const DemandGameSolution& s, Field field) {
  py::array_t<double> out({s.stages, s.levels});
  double* p = out.mutable_data();
  for (const StageOutcome& o : s.outcomes) {
    const auto& v = o.*field;
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>)
      p[o.t * s.levels + o.level] = v;
    else
      p[o.t * s.levels + o.level] = v.value_or(kNaN);
  }
  return out;
}

py::object optional_number(const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); }

const DemandGameSolution& data(py::handle self) { return *self.cast<const Solution&>().data; }

py::object fip_trace(py::object self) {
  const DemandGameSolution& s = data(self);
  if (!s.fip) return py::none();
  const FipTrace& f = *s.fip;
  py::dict d;
  d["iterations"] = f.iterations;
  d["converged"] = f.converged;
  // 1-based as fip_trace.csv, 0 on the converged iteration (the library's is 0-based, −1 there).
  py::array_t<std::int64_t> updated(static_cast<py::ssize_t>(f.updated_user.size()));
  std::int64_t* u = updated.mutable_data();
  for (std::size_t k = 0; k < f.updated_user.size(); ++k) u[k] = f.updated_user[k] < 0 ? 0 : f.updated_user[k] + 1;
  d["updated_user"] = updated;
  d["final_max_delta_v"] = f.max_delta_v.empty() ? 0.0 : f.max_delta_v.back();
  d["max_delta_v"] = view(self, f.max_delta_v);
  d["expected_potential"] = view(self, f.expected_potential);
  d["potential_sum"] = view(self, f.potential_sum);
  // Best-response dynamics of a general game (a two-tier price): the NE gap per iteration; None for FIP.
  d["ne_gap"] = f.ne_gap.empty() ? py::object(py::none()) : py::object(view(self, f.ne_gap));
  d["delta_v"] = f.delta_v.empty()
                     ? py::object(py::none())
                     : py::object(view(self, f.delta_v.data(),
                                       {static_cast<py::ssize_t>(f.iterations), static_cast<py::ssize_t>(s.users)}));
  return d;
}

// Pickling (sweeps in worker processes): every field of the solution, its arrays as bytes, and
// its scenario (which pickles as its TOML text, python/smg/_scenario.py). Restored bit for bit.
template <class T>
py::bytes raw(const T* data, std::size_t count) {
  return py::bytes(reinterpret_cast<const char*>(data), count * sizeof(T));
}

template <class T>
std::vector<T> from_raw(const py::bytes& b) {
  const std::string text = b;
  std::vector<T> out(text.size() / sizeof(T));
  std::memcpy(out.data(), text.data(), out.size() * sizeof(T));
  return out;
}

py::object maybe(const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); }
std::optional<double> maybe(const py::handle& v) {
  return v.is_none() ? std::nullopt : std::optional<double>(v.cast<double>());
}

}  // namespace

py::dict pricing_rule_dict(const PricingRule& p) {
  switch (p.family) {
    case PriceRuleFamily::Study:
      break;
    case PriceRuleFamily::PerStage: {
      py::dict d(py::arg("rule") = "per-stage", py::arg("alpha") = p.stage_alpha, py::arg("beta") = p.stage_beta);
      d["gamma1"] = p.stage_gamma1.empty() ? py::cast(p.gamma1) : py::cast(p.stage_gamma1);
      d["gamma2"] = p.stage_gamma2.empty() ? py::cast(p.gamma2) : py::cast(p.stage_gamma2);
      return d;
    }
    case PriceRuleFamily::TimeOfUse: {
      py::list blocks;
      for (const TariffBlock& b : p.blocks) blocks.append(py::make_tuple(b.first_stage, b.last_stage, b.price));
      return py::dict(py::arg("rule") = "time-of-use", py::arg("blocks") = blocks);
    }
    case PriceRuleFamily::AffineTable:
      return py::dict(py::arg("rule") = "affine-table", py::arg("a") = p.table_a, py::arg("b") = p.table_b);
    case PriceRuleFamily::TwoTier:
      return py::dict(py::arg("rule") = "two-tier", py::arg("alpha") = p.alpha, py::arg("beta") = p.beta,
                      py::arg("gamma1") = p.gamma1, py::arg("gamma2") = p.gamma2, py::arg("threshold") = p.threshold,
                      py::arg("alpha_high") = p.alpha_high);
  }
  return py::dict(py::arg("alpha") = p.alpha, py::arg("beta") = p.beta, py::arg("gamma1") = p.gamma1,
                  py::arg("gamma2") = p.gamma2);
}

namespace {

py::tuple solution_state(const Solution& sol) {
  const DemandGameSolution& s = *sol.data;
  py::list outcomes;
  for (const StageOutcome& o : s.outcomes)
    outcomes.append(py::make_tuple(o.t, o.level, o.omega, o.e, o.probability, o.a, o.b, o.total_demand, o.price,
                                   o.controllable, maybe(o.potential), maybe(o.ne_gap)));
  const std::size_t width = s.demands.empty() ? 1 : s.demands.bytes_per_demand();
  const py::bytes demands =
      s.demands.visit([&](const auto* p) { return raw(p, s.demands.stage_games() * s.demands.users()); });
  py::object fip = py::none();
  if (s.fip) {
    const FipTrace& f = *s.fip;
    fip = py::make_tuple(f.iterations, f.converged, raw(f.updated_user.data(), f.updated_user.size()),
                         raw(f.max_delta_v.data(), f.max_delta_v.size()), raw(f.delta_v.data(), f.delta_v.size()),
                         raw(f.expected_potential.data(), f.expected_potential.size()),
                         raw(f.potential_sum.data(), f.potential_sum.size()), raw(f.ne_gap.data(), f.ne_gap.size()));
  }
  py::object storage = py::none();
  if (s.storage_nashconv)
    storage = py::make_tuple(s.storage_nashconv->sum_over_users, s.storage_nashconv->mean_per_user,
                             s.storage_nashconv->method);
  const DemandGameOptions& o = sol.options;
  return py::make_tuple(1, py::cast(sol.scenario),
                        py::make_tuple(static_cast<int>(o.solver), o.profiles, o.fip.seed, o.fip.tolerance,
                                       o.fip.max_iterations, o.fip.record_delta_v),
                        py::make_tuple(s.pricing.alpha, s.pricing.beta, s.pricing.gamma1, s.pricing.gamma2), s.solver,
                        s.selection, s.users, s.stages, s.levels, outcomes,
                        py::make_tuple(width, s.demands.stage_games(), s.demands.users(), demands),
                        raw(s.values.data(), s.values.size()), maybe(s.ne_gap), maybe(s.expected_potential),
                        maybe(s.leader_payoff), fip, storage, s.seconds);
}

Solution solution_from_state(const py::tuple& t) {
  if (t.size() != 18 || t[0].cast<int>() != 1) throw py::value_error("not a pickled smg.Solution of this version");
  auto d = std::make_shared<DemandGameSolution>();
  DemandGameOptions options;
  const py::tuple o = t[2];
  options.solver = static_cast<DemandSolverKind>(o[0].cast<int>());
  options.profiles = o[1].cast<bool>();
  options.fip.seed = o[2].cast<std::uint64_t>();
  options.fip.tolerance = o[3].cast<double>();
  options.fip.max_iterations = o[4].cast<std::int64_t>();
  options.fip.record_delta_v = o[5].cast<bool>();
  const py::tuple p = t[3];
  // The scenario's own rule; a searchable family (study, two-tier) with the solution's (α, β, γ1, γ2),
  // which a pricing search may have changed.
  d->pricing = t[1].cast<std::shared_ptr<const Scenario>>()->pricing;
  if (d->pricing.searchable()) {
    d->pricing.alpha = p[0].cast<double>();
    d->pricing.beta = p[1].cast<double>();
    d->pricing.gamma1 = p[2].cast<double>();
    d->pricing.gamma2 = p[3].cast<double>();
  }
  d->solver = t[4].cast<std::string>();
  d->selection = t[5].cast<std::string>();
  d->users = t[6].cast<std::size_t>();
  d->stages = t[7].cast<int>();
  d->levels = t[8].cast<int>();
  for (const py::handle h : t[9].cast<py::list>()) {
    const py::tuple x = h.cast<py::tuple>();
    StageOutcome out;
    out.t = x[0].cast<int>();
    out.level = x[1].cast<int>();
    out.omega = x[2].cast<double>();
    out.e = x[3].cast<double>();
    out.probability = x[4].cast<double>();
    out.a = x[5].cast<double>();
    out.b = x[6].cast<double>();
    out.total_demand = x[7].cast<double>();
    out.price = x[8].cast<double>();
    out.controllable = x[9].cast<double>();
    out.potential = maybe(x[10]);
    out.ne_gap = maybe(x[11]);
    d->outcomes.push_back(out);
  }
  const py::tuple dm = t[10];
  const auto width = dm[0].cast<std::size_t>();
  const auto games = dm[1].cast<std::size_t>(), users = dm[2].cast<std::size_t>();
  if (games * users > 0) {
    const std::int32_t max = width == 1 ? 255 : width == 2 ? 65535 : std::numeric_limits<std::int32_t>::max();
    d->demands = DemandProfile(games, users, max);
    const std::string bytes = dm[3].cast<py::bytes>();
    d->demands.visit([&](auto* q) { std::memcpy(q, bytes.data(), std::min(bytes.size(), games * users * width)); });
  }
  const std::vector<double> values = from_raw<double>(t[11].cast<py::bytes>());
  d->values = LargeBuffer<double>(values.size());
  std::copy(values.begin(), values.end(), d->values.data());
  d->ne_gap = maybe(t[12]);
  d->expected_potential = maybe(t[13]);
  d->leader_payoff = maybe(t[14]);
  if (!t[15].is_none()) {
    const py::tuple f = t[15];
    FipTrace trace;
    trace.iterations = f[0].cast<std::int64_t>();
    trace.converged = f[1].cast<bool>();
    trace.updated_user = from_raw<std::int64_t>(f[2].cast<py::bytes>());
    trace.max_delta_v = from_raw<double>(f[3].cast<py::bytes>());
    trace.delta_v = from_raw<double>(f[4].cast<py::bytes>());
    trace.expected_potential = from_raw<double>(f[5].cast<py::bytes>());
    trace.potential_sum = from_raw<double>(f[6].cast<py::bytes>());
    trace.ne_gap = from_raw<double>(f[7].cast<py::bytes>());
    d->fip = std::move(trace);
  }
  if (!t[16].is_none()) {
    const py::tuple c = t[16];
    d->storage_nashconv =
        DemandGameSolution::StorageCertificate{c[0].cast<double>(), c[1].cast<double>(), c[2].cast<std::string>()};
  }
  d->seconds = t[17].cast<double>();
  return Solution{t[1].cast<std::shared_ptr<const Scenario>>(), std::move(d), options};
}

}  // namespace

py::object make_solution(std::shared_ptr<const Scenario> scenario, std::shared_ptr<const DemandGameSolution> data,
                         const DemandGameOptions& options) {
  Solution s{std::move(scenario), std::move(data), options};
  s.options.fip.progress = nullptr;
  return py::cast(std::move(s));
}

void bind_demand_game(py::module_& m) {
  using D = DemandGameSolution;
  py::class_<Solution>(m, "Solution",
                       "An equilibrium of the demand game G2 with its certificate (docs/output-format.md). Arrays "
                       "are read-only numpy views of the result (no copy) unless said otherwise; indices are 0-based, "
                       "the frames' labels 1-based as in the CLI's files.")
      .def_property_readonly("scenario", [](const Solution& s) { return s.scenario; })
      .def_property_readonly("users", [](py::handle self) { return data(self).users; })
      .def_property_readonly("stages", [](py::handle self) { return data(self).stages; })
      .def_property_readonly("levels", [](py::handle self) { return data(self).levels; })
      .def_property_readonly("solver", [](py::handle self) { return data(self).solver; })
      .def_property_readonly("selection", [](py::handle self) { return data(self).selection; })
      .def_property_readonly("pricing", [](py::handle self) { return pricing_rule_dict(data(self).pricing); })
      .def_property_readonly(
          "demands",
          [](py::object self) {
            const D& s = data(self);
            const std::vector<py::ssize_t> shape{s.stages, s.levels,
                                                 static_cast<py::ssize_t>(s.has_profiles() ? s.users : 0)};
            // uint8, uint16 or int32: the narrowest that holds the demands (DemandProfile).
            return s.demands.visit([&](const auto* p) { return py::array(view(self, p, shape)); });
          },
          "d*_i(t, level), shape (stages, levels, users), in the integer type the library stores")
      .def_property_readonly(
          "values",
          [](py::object self) {
            const auto& v = data(self).values;
            return view(self, v.data(), {static_cast<py::ssize_t>(v.size())});
          },
          "V̂_i per user")
      .def_property_readonly(
          "ne_gap", [](py::handle self) { return optional_number(data(self).ne_gap); },
          "the certificate: the largest unilateral gain over every stage game")
      .def_property_readonly(
          "leader_payoff", [](py::handle self) { return optional_number(data(self).leader_payoff); },
          "U, if the scenario has leader costs")
      .def_property_readonly("expected_potential",
                             [](py::handle self) { return optional_number(data(self).expected_potential); })
      .def_property_readonly(
          "storage_nashconv",
          [](py::handle self) -> py::object {
            const auto& c = data(self).storage_nashconv;
            if (!c) return py::none();
            return py::dict(py::arg("sum_over_users") = c->sum_over_users, py::arg("mean_per_user") = c->mean_per_user,
                            py::arg("method") = c->method);
          },
          "with storage: NashConv of the lifted equilibrium in the storage game G1, summed over users and per "
          "user, and its best-response class")
      .def_property_readonly(
          "seconds", [](py::handle self) { return data(self).seconds; }, "the solver's time")
      .def_property_readonly("omega",
                             [](py::handle self) {
                               const D& s = data(self);
                               std::vector<double> w(static_cast<std::size_t>(s.levels));
                               for (int l = 0; l < s.levels; ++l) w[l] = s.outcomes[l].omega;
                               return w;
                             })
      .def_property_readonly("energy", [](py::handle self) { return per_stage(data(self), &StageOutcome::e); })
      .def_property_readonly("probability",
                             [](py::handle self) { return per_stage(data(self), &StageOutcome::probability); })
      .def_property_readonly("price_slope", [](py::handle self) { return per_stage(data(self), &StageOutcome::a); })
      .def_property_readonly("price_intercept", [](py::handle self) { return per_stage(data(self), &StageOutcome::b); })
      .def_property_readonly("total_demand",
                             [](py::handle self) { return per_stage(data(self), &StageOutcome::total_demand); })
      .def_property_readonly("price", [](py::handle self) { return per_stage(data(self), &StageOutcome::price); })
      .def_property_readonly("controllable",
                             [](py::handle self) { return per_stage(data(self), &StageOutcome::controllable); })
      .def_property_readonly("stage_potential",
                             [](py::handle self) { return per_stage(data(self), &StageOutcome::potential); })
      .def_property_readonly("stage_ne_gap",
                             [](py::handle self) { return per_stage(data(self), &StageOutcome::ne_gap); })
      .def_property_readonly("fip", &fip_trace,
                             "FIP's trace, or None: iterations, converged, final_max_delta_v (summary.json's fip) and "
                             "arrays per iteration as fip_trace.csv: updated_user (1-based, 0 on the converged "
                             "iteration), max_delta_v, expected_potential, potential_sum, delta_v (iterations, users); "
                             "ne_gap per iteration for a two-tier rule's best-response dynamics (potentials NaN), "
                             "else None")
      .def(
          "save",
          [](const Solution& s, const std::filesystem::path& dir) {
            py::gil_scoped_release release;
            write_solution_files(dir, *s.scenario, *s.data,
                                 metadata_json(*s.scenario, lower_level_options_json(s.options)));
          },
          py::arg("dir"),
          "Writes the files of `smg solve --out DIR`: summary.json, stages.csv, demands.csv, demands.npy, "
          "fip_trace.csv (docs/output-format.md), each atomically.")
      .def("indicators", &solution_indicators, py::kw_only(), py::arg("tariff") = "rtp", py::arg("label") = py::none(),
           "The demand-response indicators of this equilibrium (docs/output-format.md, indicators.json; "
           "peak_stage 1-based): peak_demand, peak_to_average, energy, revenue, leader_payoff, users_value, "
           "surplus_renewable, controllable_energy, ..., and the load curves expected_demand, expected_price, "
           "expected_renewable (arrays over t). `tariff` and `label` name it as the report does.")
      .def("flat_baseline", &flat_baseline, py::kw_only(), py::arg("price") = py::none(),
           "The flat-tariff baseline of these users (leader/flat_tariff.hpp): every unit at one price, given, "
           "else the scenario's [baseline] flat_price, else the revenue-neutral one of this equilibrium. A dict: "
           "flat_price {value, rule}, indicators (as indicators()), demands and values per user.")
      .def(py::pickle(&solution_state, &solution_from_state))
      .def("brief_report", [](py::handle self) { return data(self).brief_report(); })
      .def("__repr__", [](py::handle self) { return "<smg.Solution " + data(self).brief_report() + ">"; });

  static const std::string solve_doc = fmt::format(
      "solve(scenario, *, progress=None, {})\n\nThe users' equilibrium of the demand game G2 at the scenario's "
      "prices (app/solve.hpp) → smg.Solution. Settings left None take the scenario's [solver] values. The GIL is "
      "released while it runs; `progress` receives smg.ProgressEvent (FIP iterations).{}",
      solve_fields().signature(), solve_fields().parameters());
  {
    py::options options;  // the docstring's first line is the signature with the settings
    options.disable_function_signatures();
    m.def(
        "solve",
        [](std::shared_ptr<const Scenario> scenario, py::object progress, const py::kwargs& kwargs) {
          app::SolveSettings settings = solve_fields().from_kwargs(kwargs, "solve");
          settings.record_delta_v = true;  // FIP's ΔV trace, so that save() writes the CLI's fip_trace.csv
          app::SolveResult r = run_job(std::move(progress), [&](const app::ProgressCallback& callback) {
            return app::solve(*scenario, settings, callback);
          });
          return make_solution(scenario, std::make_shared<const D>(std::move(r.solution)), r.options);
        },
        py::arg("scenario"), py::kw_only(), py::arg("progress") = py::none(), solve_doc.c_str());
  }
}

}  // namespace smg::python
