// smg.price (app/price.hpp) and its result smg.PriceResult: the leader's search on an (α, β)
// grid against the demand game G2 where it applies, else against the storage game G1 by FP +
// MDP at every point, and the refinement of the best point; the same job as `smg price`.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "progress.hpp"
#include "settings.hpp"
#include "smg/app/result_packets.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/price_files.hpp"

namespace smg::python {
namespace {

/// smg.price's keywords: `smg price`'s flags without the dashes. The one `seed` is the lower
/// level's, which the storage game takes too (PriceSettings::learn), as the CLI's --seed.
const SettingsFields<app::PriceSettings>& price_fields() {
  static const SettingsFields<app::PriceSettings> f = [] {
    SettingsFields<app::PriceSettings> g;
    g.SMG_SETTING("alpha", alpha).SMG_SETTING("beta", beta);
    g.options(app::price_options());
    g.SMG_SETTING("refine_alpha_bounds", refine_alpha_bounds)
        .SMG_SETTING("refine_beta_bounds", refine_beta_bounds)
        .SMG_SETTING("refine_gamma1_bounds", refine_gamma1_bounds)
        .SMG_SETTING("refine_gamma2_bounds", refine_gamma2_bounds)
        .SMG_SETTING("exact_alpha_bounds", exact_alpha_bounds)
        .SMG_SETTING("exact_beta_bounds", exact_beta_bounds)
        .SMG_SETTING("without_storage", without_storage)
        .SMG_SETTING("compare", compare);
    return g;
  }();
  return f;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using P = app::PriceResult;

const P& price_data(py::handle self) { return *self.cast<const Pricing&>().data; }

py::object optional_number(const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); }

py::dict rule_dict(const PricingRule& p) {
  if (p.family == PriceRuleFamily::PerStage) return pricing_rule_dict(p);
  return py::dict(py::arg("alpha") = p.alpha, py::arg("beta") = p.beta, py::arg("gamma1") = p.gamma1,
                  py::arg("gamma2") = p.gamma2);
}

/// The (len(alpha), len(beta)) shape of the grid.
std::vector<py::ssize_t> grid_shape(const P& p) {
  return {static_cast<py::ssize_t>(p.grid.alpha.size()), static_cast<py::ssize_t>(p.grid.beta.size())};
}

/// A strided no-copy view of the double `member` of every grid point (α-major, one struct
/// per point), shape (len(alpha), len(beta)).
template <class Point>
py::array_t<double> grid_view(py::handle self, const std::vector<Point>& points, double Point::*member) {
  const P& p = price_data(self);
  constexpr auto point = static_cast<py::ssize_t>(sizeof(Point));
  const auto B = static_cast<py::ssize_t>(p.grid.beta.size());
  return view(self, &(points.front().*member), grid_shape(p), {B * point, point});
}

/// One value per storage-game grid point as a (len(alpha), len(beta)) array (a copy), or None
/// on the demand game.
template <class T, class Value>
py::object storage_grid(py::handle self, Value value) {
  const P& p = price_data(self);
  if (!p.storage) return py::none();
  std::vector<T> out;
  out.reserve(p.storage->grid.size());
  for (const StoragePricingPoint& g : p.storage->grid) out.push_back(value(g));
  return py::array(py::cast(out)).attr("reshape")(py::cast(grid_shape(p)));
}

/// NashConv as price.json reports it.
ReportedNashConv reported(const StoragePricingPoint& g) { return reported_nashconv(g.nashconv_sum, g.nashconv_mean); }

py::dict nashconv_dict(const ReportedNashConv& v, const std::string& method, bool certificate) {
  py::dict d;
  d["nashconv_mean"] = v.mean_per_user;
  d["nashconv_sum"] = v.sum_over_users;
  d["nashconv_method"] = method;
  d["certificate"] = certificate;
  return d;
}

/// The keeper of a G1 equilibrium's Python objects: the result it lies in and the game at its
/// prices (which the result does not hold).
struct PricedGame {
  std::shared_ptr<const P> result;
  std::shared_ptr<const Scenario> scenario;  ///< the scenario at the equilibrium's prices
  std::shared_ptr<const StorageGame> game;
};

/// A learned equilibrium of G1 inside `pricing`'s result (the best grid point's or the refined
/// one) as a dict: its prices, U, the policy (smg.Policy) and its evaluation (smg.Evaluation,
/// with the history-tree NashConv when it certifies the policy), NashConv at the last
/// checkpoint, the tree certificate, FP's iterations. Keys as price.json's (but `evaluation`
/// is the smg.Evaluation; its `method` is price.json's "evaluation").
/// price.json's "nashconv_bound" (through its own writer, so the numbers are the file's), or None.
py::object bound_dict(const RelaxationBound* bound) {
  if (!bound) return py::none();
  return py::module_::import("json").attr("loads")(price_bound_json(*bound).dump());
}

/// A G1 equilibrium's certificate as price.json's keys: NashConv (fp, omd) or, learned by cce,
/// certified "CCE gap" with cce_gap_mean, cce_gap_sum, cce_gap_max, cce_gap_method, certificate.
py::dict certificate_dict(const StorageEquilibrium& eq) {
  if (const CceGapPoint* gap = eq.cce_gap()) {
    const ReportedNashConv v = reported_nashconv(gap->sum_over_users, gap->mean_per_user);
    py::dict d;
    d["certified"] = kCceGapCertificate;
    d["cce_gap_mean"] = v.mean_per_user;
    d["cce_gap_sum"] = v.sum_over_users;
    d["cce_gap_max"] = gap->max_per_user;
    d["cce_gap_method"] = gap->method;
    d["certificate"] = gap->certificate;
    return d;
  }
  const NashConvPoint& nc = eq.learning.nashconv.back();
  return nashconv_dict(reported_nashconv(nc.sum_over_users, nc.mean_per_user), nc.method, nc.certificate);
}

py::dict storage_equilibrium(const Pricing& pricing, const StorageEquilibrium& eq, const RelaxationBound* bound) {
  auto owner = std::make_shared<PricedGame>();
  owner->result = pricing.data;
  {
    py::gil_scoped_release release;
    auto at = std::make_shared<Scenario>(app::priced_scenario(*pricing.scenario, *pricing.data));
    at->pricing = eq.pricing;
    owner->game = std::make_shared<const StorageGame>(*at);
    owner->scenario = std::move(at);
  }
  py::dict d;
  d["pricing"] = rule_dict(eq.pricing);
  d["leader_payoff"] = eq.leader_payoff();
  d["leader_standard_error"] = optional_number(eq.evaluation.leader_standard_error);
  d["exact"] = eq.evaluation.exact;
  d["policy"] =
      StoragePolicy{owner->scenario, owner->game, std::shared_ptr<const Policy>(pricing.data, &eq.learning.policy)};
  d["evaluation"] = make_evaluation(owner, owner->scenario, eq.evaluation, *owner->game,
                                    eq.tree_certificate ? &*eq.tree_certificate : nullptr, bound);
  d.attr("update")(certificate_dict(eq));
  d["tree_certificate"] =
      eq.tree_certificate
          ? py::object(nashconv_dict(reported_nashconv(*eq.tree_certificate), eq.tree_certificate->method_name(),
                                     eq.tree_certificate->certificate))
          : py::object(py::none());
  d["nashconv_bound"] = bound_dict(bound);
  d["iterations"] = eq.learning.iterations;
  d["converged"] = eq.learning.converged;
  return d;
}

/// price.json's "best" without its stages (those are the equilibrium's).
py::dict best_dict(const P& p) {
  py::dict d;
  if (p.storage) {
    const StoragePricingPoint& b = p.storage->best_point();
    const StorageEquilibrium& eq = p.storage->best;
    d["alpha"] = b.alpha;
    d["beta"] = b.beta;
    d["gamma1"] = eq.pricing.gamma1;
    d["gamma2"] = eq.pricing.gamma2;
    d["leader_payoff"] = b.leader_payoff;
    d["leader_standard_error"] = optional_number(b.leader_standard_error);
    d["exact"] = b.exact;
    d["evaluation"] = to_string(eq.evaluation.method);
    d.attr("update")(certificate_dict(eq));
    d["tree_certificate"] =
        eq.tree_certificate
            ? py::object(nashconv_dict(reported_nashconv(*eq.tree_certificate), eq.tree_certificate->method_name(),
                                       eq.tree_certificate->certificate))
            : py::object(py::none());
    d["nashconv_bound"] = bound_dict(p.bound ? &*p.bound : nullptr);
    d["iterations"] = eq.learning.iterations;
    d["converged"] = eq.learning.converged;
  } else if (p.exact) {
    const ExactPricingResult& x = *p.exact;
    if (x.best.family == PriceRuleFamily::PerStage) {
      d["alpha"] = x.best.stage_alpha;
      d["beta"] = x.best.stage_beta;
    } else {
      d["alpha"] = x.best.alpha;
      d["beta"] = x.best.beta;
    }
    d["leader_payoff"] = x.leader_payoff;
    d["ne_gap"] = optional_number(x.best_solution.ne_gap);
    d["selection"] = x.best_solution.selection;
    return d;
  } else {
    const PricingGridPoint& b = p.search.best();
    d["alpha"] = b.alpha;
    d["beta"] = b.beta;
    d["leader_payoff"] = b.leader_payoff;
    if (p.search.best_solution) {
      d["ne_gap"] = optional_number(p.search.best_solution->ne_gap);
      d["selection"] = p.search.best_solution->selection;
    }
  }
  d["on_grid_edge"] = p.edge.names();
  return d;
}

/// price.json's "refinement", its trace as columns (numpy arrays), and the refined point's
/// equilibrium: an smg.Solution (G2) or a dict as PriceResult.equilibrium (G1).
py::object refinement_dict(const Pricing& pricing) {
  const P& p = *pricing.data;
  if (!p.refinement) return py::none();
  const app::PriceRefinement& r = *p.refinement;
  const RefinementResult& s = r.search;
  py::dict bounds;
  for (const auto& [name, range] : {std::pair{"alpha", &r.options.alpha}, std::pair{"beta", &r.options.beta},
                                    std::pair{"gamma1", &r.options.gamma1}, std::pair{"gamma2", &r.options.gamma2}})
    if (*range) bounds[name] = py::make_tuple((*range)->low, (*range)->high);
  py::dict start = rule_dict(s.start);
  start["leader_payoff"] = s.start_payoff;
  py::dict best = rule_dict(s.best);
  best["leader_payoff"] = s.best_payoff;
  if (r.demand) best["ne_gap"] = optional_number(r.demand->ne_gap);
  // α, β: one value per evaluation, or (per-stage) one row of α_t (β_t) per evaluation.
  const bool per_stage = s.start.family == PriceRuleFamily::PerStage;
  std::vector<double> alpha, beta, gamma1, gamma2, payoff, nashconv;
  std::vector<bool> admissible;
  for (const RefinementEvaluation& e : s.trace) {
    if (per_stage) {
      alpha.insert(alpha.end(), e.pricing.stage_alpha.begin(), e.pricing.stage_alpha.end());
      beta.insert(beta.end(), e.pricing.stage_beta.begin(), e.pricing.stage_beta.end());
    } else {
      alpha.push_back(e.pricing.alpha);
      beta.push_back(e.pricing.beta);
    }
    gamma1.push_back(e.pricing.gamma1);
    gamma2.push_back(e.pricing.gamma2);
    payoff.push_back(e.value.leader_payoff);
    admissible.push_back(e.value.admissible);
    if (e.value.nashconv) nashconv.push_back(*e.value.nashconv);
  }
  py::dict trace;
  trace["alpha"] = py::array(py::cast(alpha));
  trace["beta"] = py::array(py::cast(beta));
  if (per_stage) {
    const py::ssize_t rows = static_cast<py::ssize_t>(s.trace.size());
    const py::ssize_t stages = static_cast<py::ssize_t>(s.start.stage_alpha.size());
    trace["alpha"] = trace["alpha"].attr("reshape")(rows, stages);
    trace["beta"] = trace["beta"].attr("reshape")(rows, stages);
  }
  trace["gamma1"] = py::array(py::cast(gamma1));
  trace["gamma2"] = py::array(py::cast(gamma2));
  trace["leader_payoff"] = py::array(py::cast(payoff));
  trace["admissible"] = py::array(py::cast(admissible));
  if (r.storage) trace["nashconv_mean"] = py::array(py::cast(nashconv));  // every point's NashConv (G1)
  py::dict d;
  d["method"] = to_string(s.method);
  d["bounds"] = bounds;
  d["max_evaluations"] = r.options.max_evaluations;
  d["relative_tolerance"] = r.options.relative_tolerance;
  d["start"] = start;
  d["best"] = best;
  d["improved"] = s.improved;
  d["evaluations"] = s.evaluations;
  d["stop_reason"] = s.stop_reason;
  d["trace"] = trace;
  if (r.storage)
    d["equilibrium"] = storage_equilibrium(pricing, *r.storage, r.bound ? &*r.bound : nullptr);
  else if (r.demand)
    d["equilibrium"] =
        make_solution(pricing.scenario, std::shared_ptr<const DemandGameSolution>(pricing.data, &*r.demand), p.lower);
  else
    d["equilibrium"] = py::none();
  return d;
}

/// price.json's "exact" without the best point's stages, with the best point's equilibrium.
/// price.json's "comparison": one indicators dict per tariff (as indicators.json's), or None.
py::object comparison_list(const Pricing& pricing) {
  if (pricing.data->comparison.empty()) return py::none();
  py::list out;
  for (const app::TariffIndicators& t : pricing.data->comparison) out.append(indicators_dict(t));
  return out;
}

/// price.json's "constraints" (through its own writer, so the numbers are the file's), or None.
py::object constraints_dict(const Pricing& pricing) {
  if (!pricing.data->constraints.any()) return py::none();
  return py::module_::import("json").attr("loads")(constraints_json(*pricing.data).dump());
}

py::object exact_dict(const Pricing& pricing) {
  const P& p = *pricing.data;
  if (!p.exact) return py::none();
  const ExactPricingResult& x = *p.exact;
  py::dict d;
  d["box"] = py::dict(py::arg("alpha") = py::make_tuple(x.options.alpha_low, x.options.alpha_high),
                      py::arg("beta") = py::make_tuple(x.options.beta_low, x.options.beta_high));
  d["tolerance"] = x.options.tolerance;
  d["max_boxes"] = x.options.max_boxes;
  d["tie_rule"] = x.tie_rule;
  d["supremum"] = x.supremum;
  d["leader_payoff"] = x.leader_payoff;
  d["attained"] = x.attained;
  d["converged"] = x.converged;
  d["boxes"] = x.boxes;
  d["seconds"] = x.seconds;
  d["best"] = best_dict(p);
  py::list problems;
  for (const ExactStageOptimum& o : x.problems)
    problems.append(py::dict(py::arg("stage") = o.stage < 0 ? py::object(py::none()) : py::cast(o.stage + 1),
                             py::arg("alpha") = o.alpha, py::arg("beta") = o.beta,
                             py::arg("leader_payoff") = o.leader_payoff, py::arg("upper_bound") = o.upper_bound,
                             py::arg("attained") = o.attained, py::arg("converged") = o.converged,
                             py::arg("boxes") = o.boxes));
  d["problems"] = problems;
  d["equilibrium"] = make_solution(
      pricing.scenario, std::shared_ptr<const DemandGameSolution>(pricing.data, &x.best_solution), p.lower);
  return d;
}

std::string repr(const P& p) {
  if (p.exact)
    return fmt::format("<smg.PriceResult demand game, exact search: sup U = {:.10g}, U = {:.10g} ({}), {} boxes>",
                       p.exact->supremum, p.exact->leader_payoff, p.exact->attained ? "attained" : "not attained",
                       p.exact->boxes);
  std::string out = fmt::format("<smg.PriceResult {} game, {} x {} grid, best alpha = {}, beta = {}, U = {:.6f}",
                                p.storage ? "storage" : "demand", p.grid.alpha.size(), p.grid.beta.size(),
                                p.storage ? p.storage->best_point().alpha : p.search.best().alpha,
                                p.storage ? p.storage->best_point().beta : p.search.best().beta, p.best_payoff());
  if (p.storage && p.storage->best.cce_gap()) {
    const CceGapPoint& gap = *p.storage->best.cce_gap();
    out += fmt::format(" (CCE gap {:.3g} per user{})",
                       reported_nashconv(gap.sum_over_users, gap.mean_per_user).mean_per_user,
                       p.storage->best.learning.converged ? "" : ", not at the tolerance");
  } else if (p.storage) {
    const NashConvPoint& nc = p.storage->best.learning.nashconv.back();
    out += fmt::format(" (NashConv {:.3g} per user{})",
                       reported_nashconv(nc.sum_over_users, nc.mean_per_user).mean_per_user,
                       p.storage->best.learning.converged ? "" : ", not at the tolerance");
  }
  if (p.refinement) {
    const RefinementResult& s = p.refinement->search;
    if (!s.improved) {
      out += fmt::format("; refinement ({}): no better point", to_string(s.method));
    } else if (s.best.family == PriceRuleFamily::PerStage) {
      const auto [a_low, a_high] = std::minmax_element(s.best.stage_alpha.begin(), s.best.stage_alpha.end());
      const auto [b_low, b_high] = std::minmax_element(s.best.stage_beta.begin(), s.best.stage_beta.end());
      out += fmt::format("; refined per stage ({}): alpha_t in [{:.6g}, {:.6g}], beta_t in [{:.6g}, {:.6g}], U = {:.6f}",
                         to_string(s.method), *a_low, *a_high, *b_low, *b_high, s.best_payoff);
    } else {
      out += fmt::format(
          "; refined ({}): alpha = {:.10g}, beta = {:.10g}, gamma1 = {:.10g}, gamma2 = {:.10g}, U = {:.6f}",
          to_string(s.method), s.best.alpha, s.best.beta, s.best.gamma1, s.best.gamma2, s.best_payoff);
    }
  }
  return out + ">";
}

}  // namespace

void bind_price(py::module_& m) {
  py::class_<Pricing>(m, "PriceResult",
                      "The leader's pricing search on an (α, β) grid, against the demand game G2 where it applies, "
                      "else the storage game G1 by FP + MDP (`game`), and the refinement of the best point "
                      "(docs/python.md, docs/output-format.md: price.json). Per-point arrays have the shape "
                      "(len(alpha), len(beta)); those of one game are None on the other.")
      .def_property_readonly("scenario", [](const Pricing& p) { return p.scenario; })
      .def_property_readonly(
          "game", [](py::handle self) { return price_data(self).storage ? "storage" : "demand"; },
          "the lower level: \"demand\" (G2, solved exactly or by FIP) or \"storage\" (G1, FP + MDP)")
      .def_property_readonly("alpha", [](py::object self) { return view(self, price_data(self).grid.alpha); })
      .def_property_readonly("beta", [](py::object self) { return view(self, price_data(self).grid.beta); })
      .def_property_readonly(
          "leader_payoff",
          [](py::object self) {
            const P& p = price_data(self);
            if (p.exact) return py::object(py::none());
            return py::object(p.storage ? grid_view(self, p.storage->grid, &StoragePricingPoint::leader_payoff)
                                        : grid_view(self, p.search.grid, &PricingGridPoint::leader_payoff));
          },
          "U at every grid point (G1: a Monte Carlo estimate where not `exact`); a strided view, no copy; None with "
          "search = \"exact\"")
      .def_property_readonly(
          "ne_gap",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            if (p.storage || p.exact) return py::none();
            std::vector<double> gaps;
            for (const PricingGridPoint& g : p.search.grid) gaps.push_back(g.ne_gap.value_or(kNaN));
            return py::array(py::cast(gaps)).attr("reshape")(py::cast(grid_shape(p)));
          },
          "G2: the NE gap of each point where it was solved with profiles, else NaN (a copy)")
      .def_property_readonly(
          "leader_standard_error",
          [](py::handle self) {
            return storage_grid<double>(
                self, [](const StoragePricingPoint& g) { return g.leader_standard_error.value_or(kNaN); });
          },
          "G1: U's Monte Carlo standard error, NaN where U is exact (a copy)")
      .def_property_readonly(
          "exact",
          [](py::handle self) {
            return storage_grid<bool>(self, [](const StoragePricingPoint& g) { return g.exact; });
          },
          "G1: whether U is exact (lattice, path tree) or a Monte Carlo estimate")
      .def_property_readonly(
          "evaluation",
          [](py::handle self) {
            return storage_grid<std::string>(self, [](const StoragePricingPoint& g) { return g.evaluation; });
          },
          "G1: how U was evaluated: \"lattice\", \"tree\" or \"montecarlo\"")
      .def_property_readonly(
          "nashconv",
          [](py::handle self) {
            return storage_grid<double>(self, [](const StoragePricingPoint& g) { return reported(g).mean_per_user; });
          },
          "G1: NashConv of each point's learned policy, mean per user (price.json's nashconv_mean)")
      .def_property_readonly(
          "nashconv_sum",
          [](py::handle self) {
            return storage_grid<double>(self, [](const StoragePricingPoint& g) { return reported(g).sum_over_users; });
          },
          "G1: NashConv summed over the users")
      .def_property_readonly(
          "nashconv_method",
          [](py::handle self) {
            return storage_grid<std::string>(self, [](const StoragePricingPoint& g) { return g.nashconv_method; });
          },
          "G1: the best-response class of each point's NashConv")
      .def_property_readonly(
          "cce_gap",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            if (!p.storage || p.storage->options.algorithm != StorageAlgorithm::NoRegret) return py::none();
            return storage_grid<double>(self, [](const StoragePricingPoint& g) {
              return reported_nashconv(g.cce_gap->sum_over_users, g.cce_gap->mean_per_user).mean_per_user;
            });
          },
          "G1 with algorithm=\"cce\": the CCE gap of each point's learned mixture, mean per user (price.json's "
          "cce_gap_mean; nashconv is then NaN); else None")
      .def_property_readonly(
          "cce_gap_max",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            if (!p.storage || p.storage->options.algorithm != StorageAlgorithm::NoRegret) return py::none();
            return storage_grid<double>(self, [](const StoragePricingPoint& g) { return g.cce_gap->max_per_user; });
          },
          "G1 with algorithm=\"cce\": the largest user's CCE gap at each point; else None")
      .def_property_readonly(
          "cce_gap_sum",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            if (!p.storage || p.storage->options.algorithm != StorageAlgorithm::NoRegret) return py::none();
            return storage_grid<double>(self, [](const StoragePricingPoint& g) {
              return reported_nashconv(g.cce_gap->sum_over_users, g.cce_gap->mean_per_user).sum_over_users;
            });
          },
          "G1 with algorithm=\"cce\": the CCE gap summed over the users at each point; else None")
      .def_property_readonly(
          "cce_gap_method",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            if (!p.storage || p.storage->options.algorithm != StorageAlgorithm::NoRegret) return py::none();
            return storage_grid<std::string>(self, [](const StoragePricingPoint& g) { return g.cce_gap->method; });
          },
          "G1 with algorithm=\"cce\": the best-response class of each point's CCE gap; else None")
      .def_property_readonly(
          "iterations",
          [](py::handle self) {
            return storage_grid<std::int64_t>(self, [](const StoragePricingPoint& g) { return g.iterations; });
          },
          "G1: FP iterations run at each point")
      .def_property_readonly(
          "converged",
          [](py::handle self) {
            return storage_grid<bool>(self, [](const StoragePricingPoint& g) { return g.converged; });
          },
          "G1: whether each point reached nashconv_tolerance within the iteration cap")
      .def_property_readonly(
          "unconverged_points",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            return p.storage ? py::cast(p.storage->unconverged()) : py::none();
          },
          "G1: the number of points that did not reach the tolerance")
      .def_property_readonly(
          "search", [](py::handle self) { return price_data(self).exact ? "exact" : "grid"; },
          "how the prices were searched: \"grid\" or \"exact\" (`exact_optimum` then holds the result)")
      .def_property_readonly(
          "comparison", [](const Pricing& p) { return comparison_list(p); },
          "None without compare=True; else the tariffs side by side (flat, time_of_use_best, scenario, best, "
          "per_stage_best), each "
          "a dict as indicators.json's entries (smg.compare(*result.comparison) lays them out as a frame)")
      .def_property_readonly(
          "constraints", [](const Pricing& p) { return constraints_dict(p); },
          "None without constraints; else price.json's constraints: `given`, `at_best` (each constraint at the "
          "answer: name, value, limit, holds, slack), `binding`, `unconstrained_best`, `bills_flat_price`, "
          "`at_refined`")
      .def_property_readonly(
          "exact_optimum", [](const Pricing& p) { return exact_dict(p); },
          "None unless search = \"exact\"; else a dict as price.json's exact (box, tolerance, max_boxes, tie_rule, "
          "supremum, leader_payoff, attained, converged, boxes, seconds, best, problems) with the best point's "
          "equilibrium (an smg.Solution)")
      .def_property_readonly("best_index",
                             [](py::handle self) -> py::object {
                               const P& p = price_data(self);
                               if (p.exact) return py::none();
                               const std::size_t B = p.grid.beta.size();
                               return py::make_tuple(p.best_index() / B, p.best_index() % B);
                             })
      .def_property_readonly(
          "best", [](py::handle self) { return best_dict(price_data(self)); },
          "the best grid point with the keys of price.json's best (without its stages): alpha, beta, leader_payoff, "
          "on_grid_edge; G2: ne_gap, selection; G1: gamma1, gamma2, leader_standard_error, exact, evaluation, "
          "nashconv_mean, nashconv_sum, nashconv_method, certificate, tree_certificate, nashconv_bound (or None), "
          "iterations, converged")
      .def_property_readonly(
          "equilibrium",
          [](const Pricing& p) -> py::object {
            if (p.data->storage)
              return storage_equilibrium(p, p.data->storage->best, p.data->bound ? &*p.data->bound : nullptr);
            if (p.data->exact)
              return make_solution(p.scenario,
                                   std::shared_ptr<const DemandGameSolution>(p.data, &p.data->exact->best_solution),
                                   p.data->lower);
            if (!p.data->search.best_solution) return py::none();
            return make_solution(p.scenario,
                                 std::shared_ptr<const DemandGameSolution>(p.data, &*p.data->search.best_solution),
                                 p.data->lower);
          },
          "the best grid point's equilibrium with its certificate: G2 an smg.Solution; G1 a dict with pricing, "
          "leader_payoff, leader_standard_error, exact, policy (smg.Policy), evaluation (smg.Evaluation), "
          "nashconv_mean, nashconv_sum, nashconv_method, certificate, tree_certificate, nashconv_bound (or None), "
          "iterations, converged")
      .def_property_readonly(
          "refinement", [](const Pricing& p) { return refinement_dict(p); },
          "None without `refine`; else a dict as price.json's refinement (method, bounds, max_evaluations, "
          "relative_tolerance, start, best, improved, evaluations, stop_reason, trace as arrays) with the refined "
          "point's equilibrium (G2 an smg.Solution, G1 a dict as `equilibrium`)")
      .def_property_readonly(
          "solver",
          [](py::handle self) -> py::object {
            const P& p = price_data(self);
            return p.storage ? py::none() : py::cast(p.search.solver);
          },
          "G2: the lower level's solver")
      .def_property_readonly("seconds",
                             [](py::handle self) {
                               const P& p = price_data(self);
                               return p.storage ? p.storage->seconds : p.search.seconds;
                             })
      .def(
          "save",
          [](const Pricing& p, const std::filesystem::path& dir) {
            py::gil_scoped_release release;
            write_price_files(dir, *p.scenario, *p.data, price_metadata(*p.scenario, *p.data));
          },
          py::arg("dir"),
          "Writes the files of `smg price --out DIR`: price.json, grid.csv (and policy.json on the storage game).")
      .def(py::pickle(
          [](const Pricing& p) {
            return py::make_tuple(1, py::cast(p.scenario), packet_bytes(app::pack_price_result(*p.data)));
          },
          [](const py::tuple& t) {
            if (t.size() != 3 || t[0].cast<int>() != 1)
              throw py::value_error("not a pickled smg.PriceResult of this version");
            const std::vector<std::byte> packet = packet_of(t[2]);
            return Pricing{t[1].cast<std::shared_ptr<const Scenario>>(),
                           std::make_shared<const app::PriceResult>(app::unpack_price_result(packet))};
          }))
      .def("__repr__", [](py::handle self) { return repr(price_data(self)); });

  static const std::string price_doc = fmt::format(
      "price(scenario, *, progress=None, {})\n\nThe leader's best (α, β) on a grid, as `smg price` (app/price.hpp) → "
      "smg.PriceResult: against the demand game G2 where it applies, else the storage game G1 by FP + MDP at every "
      "point (docs/pricing.md); `refine` refines the best point. alpha, beta: the grid's axes (sequences or numpy "
      "arrays; None: the scenario's [pricing.grid], else its single value); solver, seed, tolerance, max_iterations "
      "as in smg.solve (`seed` is the storage game's too); iterations ... belief_step_exponent as in smg.learn "
      "(the cap per point, with smg price's defaults); refine_*_bounds a pair (low, high). `progress` receives "
      "smg.ProgressEvent as the command's progress (grid points, refinement evaluations, phases).{}",
      price_fields().signature(), price_fields().parameters());
  {
    py::options options;  // the docstring's first line is the signature with the settings
    options.disable_function_signatures();
    m.def(
        "price",
        [](std::shared_ptr<const Scenario> scenario, py::object progress, const py::kwargs& kwargs) {
          const app::PriceSettings settings = price_fields().from_kwargs(kwargs, "price");
          auto r = std::make_shared<const P>(run_job(std::move(progress), [&](const app::ProgressCallback& callback) {
            return app::price(*scenario, settings, callback);
          }));
          return Pricing{scenario, std::move(r)};
        },
        py::arg("scenario"), py::kw_only(), py::arg("progress") = py::none(), price_doc.c_str());
  }
}

}  // namespace smg::python
