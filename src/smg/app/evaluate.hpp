#pragma once
// smg evaluate: a stored policy of the storage game G1 evaluated (values, the leader's U,
// expected demand and price per stage game) and certified by its NashConv (docs/model.md 4.6).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/app/option_table.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/nash_conv.hpp"

namespace smg::app {

/// smg evaluate's settings: the defaults of EvaluationOptions (and NashConvOptions), each
/// written once there; what a field means and allows is its row in evaluate_options().
struct EvaluateSettings {
  std::string method = std::string(kEvaluationMethods.name(EvaluationOptions{}.method));
  std::string nashconv = "auto";                            ///< best responses: "auto", "tree", "markov" or "none"
  std::uint64_t node_limit = NashConvOptions{}.node_limit;  ///< largest path tree evaluated exactly
  /// Monte Carlo paths (when the tree is too large): 0 (default) chooses the count for `relative_error`, at
  /// most `max_samples`; a count ≥ 2 draws exactly that many.
  std::int64_t samples = EvaluationOptions{}.samples;
  double relative_error = EvaluationOptions{}.relative_error;  ///< target of the chosen count
  std::int64_t max_samples = EvaluationOptions{}.max_samples;  ///< cap of the chosen count (≥ kMonteCarloBatch)
  std::uint64_t seed = EvaluationOptions{}.seed;               ///< Monte Carlo seed (also the bound's)
  std::string bound = std::string(kNashConvBounds.name(NashConvBound::None));  ///< "none" or "information-relaxation"
  std::int64_t bound_samples = RelaxationBoundOptions{}.samples;              ///< paths of the bound
  std::string bound_penalty = std::string(kRelaxationPenalties.name(RelaxationBoundOptions{}.penalty));

  /// Throws SettingsError naming the field.
  void validate() const;
  EvaluationOptions options() const;
  /// The bound's options (with `seed`); unset when `bound` is none.
  std::optional<RelaxationBoundOptions> bound_options() const;
};

/// The name of the bound's automatic choice (smg price only: the bound when the answer has no
/// exact certificate).
inline constexpr const char* kAutomaticBound = "auto";

/// The rows of the NashConv bound (information relaxation), shared by learn, evaluate and price:
/// the settings struct has `bound`, `bound_samples` and `bound_penalty` as EvaluateSettings.
/// With `automatic` (smg price) the choices start with "auto", meaning `automatic`.
template <class S>
void add_bound_options(OptionTable<S>& t, const std::string& automatic = {}) {
  std::vector<Choice> choices =
      choices_of(kNashConvBounds, {"no bound",
                                   "information relaxation: the deviator also sees the whole renewable "
                                   "path, docs/model.md 4.8"});
  if (!automatic.empty()) choices.insert(choices.begin(), Choice{kAutomaticBound, automatic});
  t.add("bound", SMG_OPTION(bound), "An upper bound on NashConv, a certificate at any size", NumberRule{},
        std::move(choices))
      .add("bound_samples", SMG_OPTION(bound_samples),
           "Renewable paths of the bound: every path when there are at most this many, else this many sampled "
           "with `seed` (a statistical bound with its standard error)",
           NumberRule::at_least(2))
      .add("bound_penalty", SMG_OPTION(bound_penalty), "The bound's penalty (a value function V̂)", NumberRule{},
           choices_of(kRelaxationPenalties,
                      {"the Markov MDP best response's value: tightens the bound, exact when demands depend on the "
                       "stage game only",
                       "no penalty"}));
}

/// The bound's options from settings with the rows of add_bound_options; unset when `bound` is none.
template <class S>
std::optional<RelaxationBoundOptions> relaxation_bound_options(const S& s, std::uint64_t seed) {
  if (kNashConvBounds.parse(s.bound, "bound") == NashConvBound::None) return std::nullopt;
  RelaxationBoundOptions o;
  o.penalty = kRelaxationPenalties.parse(s.bound_penalty, "bound_penalty");
  o.samples = s.bound_samples;
  o.seed = seed;
  return o;
}

/// Throws SettingsError naming `bound_samples` when the bound's paths would take more than
/// kMaxSolveOperations steps (a path takes a step per stage and class, for each of `profiles`
/// profiles walked along it: a CCE gap's mixture walks every iteration's).
void require_bound_work(const StorageGame& game, const RelaxationBoundOptions& options, std::int64_t profiles = 1);

/// The options learn and evaluate share, with the same fields and meaning: the best responses of
/// NashConv, the exact tree's limit and the Monte Carlo path count.
template <class S>
void add_evaluation_options(OptionTable<S>& t) {
  t.add("nashconv", SMG_OPTION(nashconv), "Best responses for NashConv", NumberRule{},
        {{"auto", "tree up to the node limit, else markov"},
         {"tree", "exact, history-dependent"},
         {"markov", "the MDP of the private state"},
         {"none", "no NashConv"}})
      .add("node_limit", SMG_OPTION(node_limit), "Largest path tree evaluated exactly", NumberRule::at_least(1))
      .add("samples", SMG_OPTION(samples), "Monte Carlo paths when the tree is too large",
           NumberRule::at_least(2)
               .meaning("exactly that many")
               .or_value(0, "as many as `relative_error` needs, at most `max_samples`"))
      .add("relative_error", SMG_OPTION(relative_error),
           "Target of the chosen path count: standard errors of U and of the users' mean value at most this "
           "fraction of them",
           NumberRule::in(0, 1, true, true));
}

/// The options of smg evaluate (app/option_table.hpp).
const OptionTable<EvaluateSettings>& evaluate_options();

struct EvaluateResult {
  ProfileEvaluation evaluation;
  std::optional<NashConvResult> nashconv;  ///< unless nashconv = "none"
  EvaluationOptions options;               ///< resolved
  std::optional<NashConvOptions> nashconv_options;
  std::optional<RelaxationBound> bound;                  ///< unless bound = "none"
  std::optional<RelaxationBoundOptions> bound_options;  ///< as used
};

/// The classes [first, last) whose policy this process reads and evaluates. Under mpirun, when
/// nothing needs every class on every process (the lattice or Monte Carlo, NashConv by the Markov
/// MDP or none, no bound: docs/parallel.md), its part of the classes (process_shards), `sharded`;
/// else every class.
struct EvaluationClasses {
  std::size_t first = 0, last = 0;
  bool sharded = false;
};
EvaluationClasses evaluation_classes(const StorageGame& game, const EvaluateSettings& settings);

/// `policy`: of the whole game, or of this process's evaluation_classes when they are sharded
/// (the policy of their window; a collective then). The result is every class's, on every
/// process, with the bits of the run alone.
EvaluateResult evaluate(const StorageGame& game, const Policy& policy, const EvaluateSettings& settings = {});

}  // namespace smg::app
