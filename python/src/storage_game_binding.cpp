// smg.learn, smg.evaluate and smg.load_policy (app/learn.hpp, app/evaluate.hpp,
// results/storage_files.hpp) and their results: smg.LearnResult, smg.Policy, smg.Evaluation.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <variant>

#include "bindings.hpp"
#include "progress.hpp"
#include "settings.hpp"
#include "smg/app/evaluate.hpp"
#include "smg/app/result_packets.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/storage_files.hpp"

namespace smg::python {

const SettingsFields<app::LearnSettings>& learn_fields() {
  static const SettingsFields<app::LearnSettings> f = [] {
    SettingsFields<app::LearnSettings> g;
    g.options(app::learn_options());
    return g;
  }();
  return f;
}

namespace {

const SettingsFields<app::EvaluateSettings>& evaluate_fields() {
  static const SettingsFields<app::EvaluateSettings> f = [] {
    SettingsFields<app::EvaluateSettings> g;
    g.options(app::evaluate_options());
    return g;
  }();
  return f;
}

struct Evaluated {
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const StorageGame> game;
  app::EvaluateResult result;
};

/// count(i) of every class, a copy.
py::array class_counts(const StorageGame& game) {
  std::vector<std::int64_t> counts;
  for (std::size_t i = 0; i < game.classes(); ++i) counts.push_back(game.count(i));
  return py::array(py::cast(counts));
}

py::object optional_number(const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); }

py::dict sales_dict(const SalesTotals& s) {
  py::dict d;
  d["revenue"] = s.revenue, d["surplus"] = s.surplus, d["controllable"] = s.controllable, d["spread"] = s.spread;
  return d;
}

/// The columns of policy.csv (smg learn --out): class, t, level, omega, b, d, c, probability
/// for every action with probability > 0; labels 1-based.
py::dict policy_columns(const StorageGame& game, const Policy& policy) {
  std::vector<std::int64_t> user;
  std::vector<std::int32_t> t_col, level_col, b_col, d_col, c_col;
  std::vector<double> omega, probability;
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          const double* pi = policy.probability.data() + game.probability_index(i, t, l, b);
          for (int k = 0; k < game.action_count(i, t, l, b); ++k)
            if (pi[k] > 0) {
              const StorageAction a = game.action(i, t, l, b, k);
              user.push_back(static_cast<std::int64_t>(i) + 1);
              t_col.push_back(t + 1);
              level_col.push_back(l + 1);
              omega.push_back(game.chain().level(l));
              b_col.push_back(b);
              d_col.push_back(a.demand);
              c_col.push_back(a.consumption);
              probability.push_back(pi[k]);
            }
        }
  py::dict d;
  d["class"] = py::array(py::cast(user));
  d["t"] = py::array(py::cast(t_col));
  d["level"] = py::array(py::cast(level_col));
  d["omega"] = py::array(py::cast(omega));
  d["b"] = py::array(py::cast(b_col));
  d["d"] = py::array(py::cast(d_col));
  d["c"] = py::array(py::cast(c_col));
  d["probability"] = py::array(py::cast(probability));
  return d;
}

/// The action probabilities of class i at state (t, level, b): ((d, c) pairs, probabilities).
py::tuple state_distribution(py::object self, std::size_t i, int t, int l, int b) {
  const StoragePolicy& p = self.cast<const StoragePolicy&>();
  const StorageGame& g = *p.game;
  if (i >= g.classes()) throw py::index_error(fmt::format("class {} is not in 0..{}", i, g.classes() - 1));
  if (t < 0 || t >= g.stages()) throw py::index_error(fmt::format("t {} is not in 0..{}", t, g.stages() - 1));
  if (l < 0 || l >= g.levels()) throw py::index_error(fmt::format("level {} is not in 0..{}", l, g.levels() - 1));
  if (b < 0 || b >= g.storage_levels(i))
    throw py::index_error(fmt::format("b {} is not in 0..{}", b, g.storage_levels(i) - 1));
  const auto A = static_cast<py::ssize_t>(g.action_count(i, t, l, b));
  py::array_t<std::int32_t> actions({A, py::ssize_t{2}});
  auto a = actions.mutable_unchecked<2>();
  for (int k = 0; k < A; ++k) {
    const StorageAction x = g.action(i, t, l, b, k);
    a(k, 0) = x.demand;
    a(k, 1) = x.consumption;
  }
  return py::make_tuple(actions, view(self, p.data->probability.data() + g.probability_index(i, t, l, b), {A}));
}

/// `policy` (an smg.Policy or a policy file) as a policy of `scenario`'s game. A Policy of
/// another scenario object is checked against this game as its file would be.
StoragePolicy policy_for(const std::shared_ptr<const Scenario>& scenario, py::handle policy) {
  if (py::isinstance<StoragePolicy>(policy)) {
    const StoragePolicy& p = policy.cast<const StoragePolicy&>();
    if (p.scenario == scenario) return p;
    py::gil_scoped_release release;
    auto game = std::make_shared<const StorageGame>(*scenario);
    std::ostringstream text;
    write_policy_json(text, *p.game, *p.data, nullptr);
    auto data = std::make_shared<const Policy>(parse_policy(text.str(), "policy", *game));
    return {scenario, std::move(game), std::move(data)};
  }
  const auto file = policy.cast<std::filesystem::path>();
  py::gil_scoped_release release;
  auto game = std::make_shared<const StorageGame>(*scenario);
  auto data = std::make_shared<const Policy>(read_policy_file(file, *game));
  return {scenario, std::move(game), std::move(data)};
}

/// A bound by information relaxation (NashConv's or the CCE gap's) as Evaluation's properties give it.
py::dict relaxation_bound_dict(py::object self, const RelaxationBound& b) {
  py::dict d;
  const ReportedNashConv v = reported_nashconv(b.sum_over_users, b.mean_per_user);
  d["kind"] = "information relaxation";
  d["method"] = b.method_name();
  d["exact"] = b.exact;
  d["paths"] = b.paths;
  d["seed"] = b.exact ? py::none() : py::cast(b.seed);
  d["penalty"] = b.penalty;
  d["sum_over_users"] = v.sum_over_users;
  d["mean_per_user"] = v.mean_per_user;
  d["standard_error"] = b.standard_error;
  d["confidence_bound"] = v.mean_per_user + 2 * b.standard_error;
  d["gains"] = view(self, b.gains);
  d["gain_standard_errors"] = view(self, b.gain_standard_errors);
  d["relaxed_values"] = view(self, b.relaxed_values);
  d["seconds"] = b.seconds;
  return d;
}

}  // namespace

py::object make_evaluation(std::shared_ptr<const void> owner, std::shared_ptr<const Scenario> scenario,
                           const ProfileEvaluation& data, const StorageGame& game, const NashConvResult* nashconv,
                           const RelaxationBound* bound) {
  return py::cast(Evaluation{std::move(owner), std::move(scenario), &data, &game, nashconv, bound});
}

namespace {

// Pickles (docs/python.md): the scenario (pickled as itself: its TOML text) and the result's
// packet (app/result_packets.hpp); the storage game is built again from the scenario.
py::tuple evaluation_state(const Evaluation& e) {
  if (!e.scenario)
    throw py::type_error("this smg.Evaluation does not know the scenario of its game, so it cannot be pickled");
  app::EvaluateResult r;
  r.evaluation = *e.data;
  if (e.nashconv) r.nashconv = *e.nashconv;
  if (e.bound) r.bound = *e.bound;
  // The size of the game's policy layout goes along: a scenario that would come back as another
  // game (a priced copy without batteries, read back from its text with them) is refused on loading.
  return py::make_tuple(1, py::cast(e.scenario), packet_bytes(app::pack_evaluate_result(r)),
                        Policy::uniform(*e.game).probability.size());
}

Evaluation evaluation_from_state(const py::tuple& t) {
  if (t.size() != 4 || t[0].cast<int>() != 1) throw py::value_error("not a pickled smg.Evaluation of this version");
  auto scenario = t[1].cast<std::shared_ptr<const Scenario>>();
  const std::vector<std::byte> packet = packet_of(t[2]);
  auto out = std::make_shared<Evaluated>(
      Evaluated{scenario, std::make_shared<const StorageGame>(*scenario), app::unpack_evaluate_result(packet)});
  const app::EvaluateResult& r = out->result;
  if (r.evaluation.values.size() != out->game->classes() ||
      Policy::uniform(*out->game).probability.size() != t[3].cast<std::size_t>())
    throw smg::Error("a pickled smg.Evaluation does not fit the storage game of its scenario (" + scenario->name +
                     "); pickle the result it came from (e.g. the whole smg.PriceResult)");
  return Evaluation{out,
                    scenario,
                    &r.evaluation,
                    out->game.get(),
                    r.nashconv ? &*r.nashconv : nullptr,
                    r.bound ? &*r.bound : nullptr};
}

py::tuple policy_state(const StoragePolicy& p) {
  if (!p.scenario) throw py::type_error("this smg.Policy does not know its scenario, so it cannot be pickled");
  const std::vector<double>& q = p.data->probability;
  return py::make_tuple(1, py::cast(p.scenario),
                        py::bytes(reinterpret_cast<const char*>(q.data()), q.size() * sizeof(double)));
}

StoragePolicy policy_from_state(const py::tuple& t) {
  if (t.size() != 3 || t[0].cast<int>() != 1) throw py::value_error("not a pickled smg.Policy of this version");
  auto scenario = t[1].cast<std::shared_ptr<const Scenario>>();
  const std::string bytes = t[2].cast<py::bytes>();
  auto game = std::make_shared<const StorageGame>(*scenario);
  Policy policy;
  policy.probability.resize(bytes.size() / sizeof(double));
  std::memcpy(policy.probability.data(), bytes.data(), policy.probability.size() * sizeof(double));
  // A scenario that pickled as another game (e.g. a priced copy without batteries, read back from
  // its text with them) is refused, not taken for this policy's.
  if (bytes.size() % sizeof(double) != 0 || policy.probability.size() != Policy::uniform(*game).probability.size())
    throw smg::Error("a pickled smg.Policy does not fit the storage game of its scenario (" + scenario->name +
                     "); pickle the result it came from (e.g. the whole smg.PriceResult)");
  return {scenario, std::move(game), std::make_shared<const Policy>(std::move(policy))};
}

py::tuple learning_state(const Learning& l) {
  return py::make_tuple(1, py::cast(l.scenario), packet_bytes(app::pack_learn_result(*l.data)));
}

Learning learning_from_state(const py::tuple& t) {
  if (t.size() != 3 || t[0].cast<int>() != 1) throw py::value_error("not a pickled smg.LearnResult of this version");
  auto scenario = t[1].cast<std::shared_ptr<const Scenario>>();
  const std::vector<std::byte> packet = packet_of(t[2]);
  return Learning{scenario, std::make_shared<const app::LearnResult>(
                                app::unpack_learn_result(packet, app::storage_game(*scenario)))};
}

}  // namespace

void bind_storage_game(py::module_& m) {
  py::class_<StoragePolicy>(m, "Policy",
                            "A mixed private Markovian strategy profile of the storage game G1 "
                            "(docs/storage-game.md), with the game it belongs to.")
      .def_property_readonly("scenario", [](const StoragePolicy& p) { return p.scenario; })
      .def_property_readonly("users", [](const StoragePolicy& p) { return p.game->users(); })
      .def_property_readonly(
          "classes", [](const StoragePolicy& p) { return p.game->classes(); },
          "the classes of identical users: the policy has one strategy per class")
      .def_property_readonly(
          "counts", [](const StoragePolicy& p) { return class_counts(*p.game); }, "users per class (a copy)")
      .def_property_readonly("stages", [](const StoragePolicy& p) { return p.game->stages(); })
      .def_property_readonly("levels", [](const StoragePolicy& p) { return p.game->levels(); })
      .def_property_readonly(
          "probabilities",
          [](py::object self) { return view(self, self.cast<const StoragePolicy&>().data->probability); },
          "every action probability, flat in the game's layout (a view)")
      .def("distribution", &state_distribution, py::arg("class_"), py::arg("t"), py::arg("level"), py::arg("b"),
           "The feasible actions of class `class_` (its every member) at state (t, level, b) (0-based) as an "
           "(A, 2) array of (d, c), and their probabilities (a view).")
      .def("_frame_columns", [](const StoragePolicy& p) { return policy_columns(*p.game, *p.data); })
      .def(
          "save",
          [](const StoragePolicy& p, const std::filesystem::path& file) {
            py::gil_scoped_release release;
            const Json metadata = p.scenario ? metadata_json(*p.scenario, nullptr) : version_metadata();
            write_file_atomically(file, [&](std::ostream& out) { write_policy_json(out, *p.game, *p.data, metadata); });
          },
          py::arg("path"), "Writes the policy file (JSON, as smg learn --out's policy.json; smg evaluate --policy).")
      .def(py::pickle(&policy_state, &policy_from_state))
      .def("__repr__", [](const StoragePolicy& p) {
        return fmt::format("<smg.Policy {} users in {} classes, {} stages x {} levels>", p.game->users(),
                           p.game->classes(), p.game->stages(), p.game->levels());
      });

  m.def(
      "load_policy",
      [](std::shared_ptr<const Scenario> scenario, py::object path) { return policy_for(scenario, path); },
      py::arg("scenario"), py::arg("path"),
      "Reads a policy file (as smg learn --out writes it) for the storage game of `scenario`; smg.Error names "
      "the file and the JSON path when it is not a complete, feasible policy of that game.");

  auto eval = [](py::handle self) -> const ProfileEvaluation& { return *self.cast<const Evaluation&>().data; };
  py::class_<Evaluation>(m, "Evaluation",
                         "A policy of the storage game evaluated: values, the leader's U, expected demand and price "
                         "per stage game, and NashConv when computed (docs/storage-game.md).")
      .def_property_readonly("method", [eval](py::handle self) { return to_string(eval(self).method); })
      .def_property_readonly("exact", [eval](py::handle self) { return eval(self).exact; })
      .def_property_readonly(
          "values", [eval](py::object self) { return view(self, eval(self).values); },
          "V_i of a member of each class (a view)")
      .def_property_readonly(
          "counts", [](py::handle self) { return class_counts(*self.cast<const Evaluation&>().game); },
          "users per class (a copy)")
      .def_property_readonly(
          "value_standard_errors", [eval](py::object self) { return view(self, eval(self).value_standard_errors); },
          "Monte Carlo only (else empty)")
      .def_property_readonly(
          "bills", [eval](py::object self) { return view(self, eval(self).bills); },
          "a member of each class's expected bill E[Σ_t P^t·d_i^t], money (a view)")
      .def_property_readonly(
          "bill_standard_errors", [eval](py::object self) { return view(self, eval(self).bill_standard_errors); },
          "Monte Carlo only (else empty)")
      .def_property_readonly("leader_payoff",
                             [eval](py::handle self) { return optional_number(eval(self).leader_payoff); })
      .def_property_readonly("leader_standard_error",
                             [eval](py::handle self) { return optional_number(eval(self).leader_standard_error); })
      .def_property_readonly(
          "sales", [eval](py::handle self) { return sales_dict(eval(self).sales); },
          "the aggregator's sales over the horizon (docs/storage-game.md): revenue, surplus, controllable, spread")
      .def_property_readonly(
          "sales_standard_errors",
          [eval](py::handle self) -> py::object {
            const auto& se = eval(self).sales_standard_errors;
            return se ? py::object(sales_dict(*se)) : py::object(py::none());
          },
          "Monte Carlo only (else None)")
      .def_property_readonly(
          "nodes", [eval](py::handle self) { return eval(self).nodes; }, "path-tree nodes, or Monte Carlo samples")
      .def_property_readonly("seconds", [eval](py::handle self) { return eval(self).seconds; })
      .def("_stage_columns",
           [eval](py::handle self) {
             const ProfileEvaluation& e = eval(self);
             std::vector<std::int32_t> t, level;
             std::vector<double> energy, probability, total, price;
             for (const StageExpectation& s : e.stages) {
               t.push_back(s.t + 1);
               level.push_back(s.level + 1);
               energy.push_back(s.e);
               probability.push_back(s.probability);
               total.push_back(s.total_demand);
               price.push_back(s.price);
             }
             py::dict d;
             d["t"] = py::array(py::cast(t));
             d["level"] = py::array(py::cast(level));
             d["e"] = py::array(py::cast(energy));
             d["probability"] = py::array(py::cast(probability));
             d["total_demand"] = py::array(py::cast(total));
             d["price"] = py::array(py::cast(price));
             return d;
           })
      .def_property_readonly(
          "nashconv",
          [](py::object self) -> py::object {
            const NashConvResult* nc = self.cast<const Evaluation&>().nashconv;
            if (!nc) return py::none();
            py::dict d;
            const ReportedNashConv v = reported_nashconv(*nc);
            d["sum_over_users"] = v.sum_over_users;
            d["mean_per_user"] = v.mean_per_user;
            d["method"] = nc->method_name();
            d["certificate"] = nc->certificate;
            d["values"] = view(self, nc->values);
            d["best_response_values"] = view(self, nc->best_response_values);
            d["seconds"] = nc->seconds;
            return d;
          },
          "NashConv summed over users and per user, its best-response class (method), whether it is a certificate, "
          "V_i and V_i(BR_i) per class; or None")
      .def_property_readonly(
          "nashconv_bound",
          [](py::object self) -> py::object {
            const RelaxationBound* b = self.cast<const Evaluation&>().bound;
            if (!b || b->bounds != kNashConvCertificate) return py::none();
            return relaxation_bound_dict(self, *b);
          },
          "The NashConv bound by information relaxation (bound=\"information-relaxation\"; docs/model.md 4.8): "
          "mean per user and sum over users, standard error (0 when exact), confidence_bound = mean + 2·SE "
          "(one-sided, about 97.7 %), paths, seed, penalty, per class the gains' bounds; or None")
      .def_property_readonly(
          "cce_gap_bound",
          [](py::object self) -> py::object {
            const RelaxationBound* b = self.cast<const Evaluation&>().bound;
            if (!b || b->bounds != kCceGapCertificate) return py::none();
            return relaxation_bound_dict(self, *b);
          },
          "learn(algorithm=\"cce\", bound=\"information-relaxation\", bound_penalty=\"none\"): the bound on the "
          "CCE gap of the empirical play (docs/model.md 4.8), with the keys of nashconv_bound; or None")
      .def("indicators", &evaluation_indicators, py::kw_only(), py::arg("tariff") = "learned",
           py::arg("label") = "the storage game's policy",
           "The demand-response indicators of this policy (indicators.json's entry, as Solution.indicators(); "
           "revenue, surplus and controllable energy as evaluated, demand_spread and the Monte Carlo standard "
           "errors with them).")
      .def(py::pickle(&evaluation_state, &evaluation_from_state))
      .def("__repr__", [eval](py::handle self) {
        const ProfileEvaluation& e = eval(self);
        return fmt::format("<smg.Evaluation {} ({}), {} classes{}>", to_string(e.method),
                           e.exact ? "exact" : "Monte Carlo", e.values.size(),
                           e.leader_payoff ? fmt::format(", U = {:.6f}", *e.leader_payoff) : std::string());
      });

  static const std::string evaluate_doc = fmt::format(
      "evaluate(scenario, policy, *, {})\n\nEvaluates a policy of the scenario's storage game (app/evaluate.hpp) → "
      "smg.Evaluation. `policy`: an smg.Policy or the path of a policy file. The GIL is released while it runs.{}",
      evaluate_fields().signature(), evaluate_fields().parameters());
  {
    py::options options;  // the docstring's first line is the signature with the settings
    options.disable_function_signatures();
    m.def(
        "evaluate",
        [](std::shared_ptr<const Scenario> scenario, py::object policy, const py::kwargs& kwargs) {
          const app::EvaluateSettings settings = evaluate_fields().from_kwargs(kwargs, "evaluate");
          settings.validate();  // before reading the policy
          const StoragePolicy p = policy_for(scenario, policy);
          std::shared_ptr<Evaluated> out;
          {
            py::gil_scoped_release release;
            out = std::make_shared<Evaluated>(Evaluated{scenario, p.game, app::evaluate(*p.game, *p.data, settings)});
          }
          const app::EvaluateResult& r = out->result;
          return make_evaluation(out, out->scenario, r.evaluation, *out->game, r.nashconv ? &*r.nashconv : nullptr,
                                 r.bound ? &*r.bound : nullptr);
        },
        py::arg("scenario"), py::arg("policy"), evaluate_doc.c_str());
  }

  using L = app::LearnResult;
  auto learned = [](py::handle self) -> const L& { return *self.cast<const Learning&>().data; };
  py::class_<Learning>(m, "LearnResult",
                       "The storage game G1 learned by FP + MDP (docs/storage-game.md): NashConv at the checkpoints, "
                       "the final policy and its evaluation.")
      .def_property_readonly("scenario", [](const Learning& l) { return l.scenario; })
      .def_property_readonly("iterations", [learned](py::handle self) { return learned(self).learning.iterations; })
      .def_property_readonly("variant", [learned](py::handle self) { return learned(self).learning.variant; })
      .def_property_readonly(
          "seed", [learned](py::handle self) { return learned(self).seed; }, "the seed used")
      .def_property_readonly(
          "schedule", [learned](py::handle self) { return learned(self).learning.schedule; },
          "the checkpoints, in words")
      .def_property_readonly("checkpoints",
                             [learned](py::object self) { return view(self, learned(self).learning.checkpoints); })
      .def_property_readonly("nashconv_iterations",
                             [learned](py::handle self) {
                               std::vector<std::int64_t> k;
                               for (const NashConvPoint& p : learned(self).learning.nashconv) k.push_back(p.iteration);
                               return py::array(py::cast(k));
                             })
      .def_property_readonly(
          "nashconv_sum_over_users",
          [learned](py::handle self) {
            std::vector<double> v;
            for (const NashConvPoint& p : learned(self).learning.nashconv)
              v.push_back(reported_nashconv(p.sum_over_users, p.mean_per_user).sum_over_users);
            return py::array(py::cast(v));
          },
          "NashConv of the averaged policy summed over users at each checkpoint (nashconv_iterations), a copy")
      .def_property_readonly(
          "nashconv_mean_per_user",
          [learned](py::handle self) {
            std::vector<double> v;
            for (const NashConvPoint& p : learned(self).learning.nashconv)
              v.push_back(reported_nashconv(p.sum_over_users, p.mean_per_user).mean_per_user);
            return py::array(py::cast(v));
          },
          "NashConv of the averaged policy per user at each checkpoint (nashconv_iterations), a copy")
      .def_property_readonly(
          "certificate", [learned](py::handle self) { return learned(self).learning.certificate; },
          "what the checkpoints certify: \"NashConv\" (fp, omd) or \"CCE gap\" (cce: the cce_gap_* columns)")
      .def_property_readonly("cce_gap_iterations",
                             [learned](py::handle self) {
                               std::vector<std::int64_t> k;
                               for (const CceGapPoint& p : learned(self).learning.cce_gap) k.push_back(p.iteration);
                               return py::array(py::cast(k));
                             })
      .def_property_readonly(
          "cce_gap_sum_over_users",
          [learned](py::handle self) {
            std::vector<double> v;
            for (const CceGapPoint& p : learned(self).learning.cce_gap)
              v.push_back(reported_nashconv(p.sum_over_users, p.mean_per_user).sum_over_users);
            return py::array(py::cast(v));
          },
          "CCE gap of the empirical distribution of joint play summed over users at each checkpoint (cce only), a "
          "copy")
      .def_property_readonly(
          "cce_gap_mean_per_user",
          [learned](py::handle self) {
            std::vector<double> v;
            for (const CceGapPoint& p : learned(self).learning.cce_gap)
              v.push_back(reported_nashconv(p.sum_over_users, p.mean_per_user).mean_per_user);
            return py::array(py::cast(v));
          },
          "CCE gap per user at each checkpoint (cce only), a copy")
      .def_property_readonly(
          "cce_gap_max_per_user",
          [learned](py::handle self) {
            std::vector<double> v;
            for (const CceGapPoint& p : learned(self).learning.cce_gap) v.push_back(p.max_per_user);
            return py::array(py::cast(v));
          },
          "the largest CCE gap of a user at each checkpoint (cce only), a copy")
      .def_property_readonly("cce_gap_methods",
                             [learned](py::handle self) {
                               std::vector<std::string> v;
                               for (const CceGapPoint& p : learned(self).learning.cce_gap) v.push_back(p.method);
                               return v;
                             })
      .def_property_readonly("nashconv_methods",
                             [learned](py::handle self) {
                               std::vector<std::string> v;
                               for (const NashConvPoint& p : learned(self).learning.nashconv) v.push_back(p.method);
                               return v;
                             })
      .def_property_readonly(
          "beliefs",
          [learned](py::object self) {
            const L& l = learned(self);
            return view(self, l.learning.beliefs.data(),
                        {static_cast<py::ssize_t>(l.game.classes()), l.game.stages(), l.game.levels()});
          },
          "each class's belief m_i(t, e) about its members' others' total demand, shape (classes, stages, levels)")
      .def_property_readonly("policy",
                             [](const Learning& l) {
                               return StoragePolicy{l.scenario,
                                                    std::shared_ptr<const StorageGame>(l.data, &l.data->game),
                                                    std::shared_ptr<const Policy>(l.data, &l.data->learning.policy)};
                             })
      .def_property_readonly(
          "evaluation",
          [](const Learning& l) {
            return make_evaluation(l.data, l.scenario, l.data->evaluation, l.data->game, nullptr,
                                   l.data->bound ? &*l.data->bound : nullptr);
          },
          "the final policy evaluated (smg.Evaluation)")
      .def_property_readonly("values",
                             [learned](py::object self) { return view(self, learned(self).evaluation.values); })
      .def_property_readonly(
          "leader_payoff",
          [learned](py::handle self) { return optional_number(learned(self).evaluation.leader_payoff); })
      .def_property_readonly(
          "cce_band",
          [learned](py::handle self) -> py::object {
            const L& r = learned(self);
            if (!r.cce_band) return py::none();
            return py::module_::import("json").attr("loads")(cce_band_json(r.game, *r.cce_band, r.evaluation).dump());
          },
          "The CCE band (cce_band; docs/model.md 2.6): learn.json's \"cce_band\" as a dict (lowest, highest, "
          "stages, under_the_cce with the learned play's U, revenue, peak and in_band), or None when not computed")
      .def_property_readonly("seconds", [learned](py::handle self) { return learned(self).learning.seconds; })
      .def_property_readonly("nashconv_seconds",
                             [learned](py::handle self) { return learned(self).learning.nashconv_seconds; })
      .def(
          "save",
          [](const Learning& l, const std::filesystem::path& dir) {
            py::gil_scoped_release release;
            const L& r = *l.data;
            write_learning_files(dir, *l.scenario, r.game, r.learning, r.evaluation, learn_metadata(*l.scenario, r),
                                 r.bound, r.cce_band);
          },
          py::arg("dir"),
          "Writes the files of `smg learn --out DIR`: learn.json, policy.json, nashconv.csv, classes.csv, "
          "action_probabilities.csv, policy.csv.")
      .def("brief_report", [learned](py::handle self) { return learned(self).learning.brief_report(); })
      .def(py::pickle(&learning_state, &learning_from_state))
      .def("__repr__",
           [learned](py::handle self) { return "<smg.LearnResult " + learned(self).learning.brief_report() + ">"; });

  static const std::string learn_doc = fmt::format(
      "learn(scenario, *, progress=None, {})\n\nThe storage game G1 learned by fictitious play with MDP best "
      "responses (app/learn.hpp) → smg.LearnResult. seed None: the scenario's [solver] seed. The GIL is released "
      "while it runs; `progress` receives an smg.ProgressEvent per iteration; Ctrl-C (or an exception the "
      "callback raises) stops it.{}",
      learn_fields().signature(), learn_fields().parameters());
  {
    py::options options;  // the docstring's first line is the signature with the settings
    options.disable_function_signatures();
    m.def(
        "learn",
        [](std::shared_ptr<const Scenario> scenario, py::object progress, const py::kwargs& kwargs) {
          const app::LearnSettings settings = learn_fields().from_kwargs(kwargs, "learn");
          auto r = std::make_shared<const L>(run_job(std::move(progress), [&](const app::ProgressCallback& callback) {
            return app::learn(*scenario, settings, callback);
          }));
          return Learning{scenario, std::move(r)};
        },
        py::arg("scenario"), py::kw_only(), py::arg("progress") = py::none(), learn_doc.c_str());
  }
}

}  // namespace smg::python
