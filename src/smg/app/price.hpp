#pragma once
// smg price: the leader's best (α, β) on a grid (docs/model.md 4.7), then optionally a continuous
// refinement of the best point (leader/price_refinement).
//   G2 applies (linear utility, liftable storage): each point's lower level is solved exactly
//     (potential maximiser or FIP), the best point re-solved with profiles so that it carries
//     its NE-gap certificate;
//   otherwise (utility tables, storage that matters): each point's lower level is the storage
//     game's FP + MDP equilibrium (options as `smg learn`), warm-started from a neighbouring
//     point and stopped at a NashConv tolerance or the iteration cap (leader/storage_pricing);
//     the best point carries its learned policy and NashConv.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "smg/app/evaluate.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/progress.hpp"
#include "smg/app/solve.hpp"
#include "smg/app/tariff_comparison.hpp"
#include "smg/leader/exact_pricing.hpp"
#include "smg/leader/grid_edge.hpp"
#include "smg/leader/price_refinement.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/leader/storage_pricing.hpp"

namespace smg::app {

/// How smg price searches the leader's prices: the grid (default, then optionally refined) or
/// the exact optimum on G2 (leader/exact_pricing.hpp, docs/model.md 4.7a).
enum class PriceSearch { Grid, Exact };
inline constexpr EnumTable<PriceSearch, 2> kPriceSearches{
    {{{PriceSearch::Grid, "grid"}, {PriceSearch::Exact, "exact"}}}};

/// The FP + MDP options of `smg price` on the storage game: those of `smg learn` except the
/// expected variant, reach-weighted averaging, steps k^−0.9, a cap of 20,000 iterations per
/// point and NashConv every 10 iterations,
/// which reach a NashConv tolerance of 1e-4 per user where the defaults of `smg learn` (the
/// source's algorithm) stall with storage (docs/pricing.md). NashConv `auto` at the
/// checkpoints: the history tree up to 10^4 nodes, else the Markov MDP (and the answer
/// certified by the tree when it fits the node limit).
LearnSettings pricing_learn_settings();

struct PriceSettings {
  /// The axes of the grid; unset: the scenario's [pricing.grid], else its single α (β).
  std::optional<std::vector<double>> alpha, beta;
  /// The demand game's solver (where G2 applies).
  LowerLevelSettings lower;
  /// The storage game's FP + MDP at every point (where G2 does not apply), as `smg learn`:
  /// `iterations` is the cap per point. Its seed (episodes, Monte Carlo): `learn.seed`, else
  /// `lower.seed` (one `seed` for both games), else the scenario's.
  LearnSettings learn = pricing_learn_settings();
  /// The tolerance of a point's certificate (> 0): it stops at the first checkpoint with NashConv
  /// (mean per user) ≤ this, or with `learn.algorithm` cce the CCE gap of its mixture (then
  /// `refine` and bound = information-relaxation, which compare or bound NashConv, are refused).
  double nashconv_tolerance = 1e-4;
  /// Start each point from its neighbour's policy and beliefs (true), or from the uniform play
  /// (false); unset: warm with fp and omd, cold with cce, whose regret matching throws a warm
  /// start away and then needs more iterations (docs/pricing.md). warm_start_resolved() says which.
  std::optional<bool> warm_start;
  /// A warm-started point's FP steps as if this many iterations had been run (≥ 0): its first
  /// steps keep most of the neighbour's policy (docs/pricing.md).
  std::int64_t warm_step_offset = 0;
  /// `warm_start`, or its default for `learn.algorithm`.
  bool warm_start_resolved() const;
  /// Storage game: the answer's NashConv bound by information relaxation (docs/model.md 4.8, rows
  /// of add_bound_options): "auto" (default) bounds it when its NashConv is no certificate (the
  /// path tree above the node limit, the Markov MDP approximate), "information-relaxation"
  /// always, "none" never. Its paths are sampled with the storage game's seed (learn.seed, else
  /// lower.seed, else the scenario's).
  std::string bound = kAutomaticBound;
  std::int64_t bound_samples = RelaxationBoundOptions{}.samples;
  std::string bound_penalty = std::string(kRelaxationPenalties.name(RelaxationBoundOptions{}.penalty));
  /// Continuous refinement of the best grid point: "none" (default), "nelder-mead", "bobyqa"
  /// or "sbplx" (NLopt's LN_NELDERMEAD, LN_BOBYQA, LN_SBPLX).
  std::string refine = "none";
  /// {low, high} of each parameter. α, β: default the grid's range (an axis of one value stays
  /// fixed); γ1, γ2 are refined only when given. Bounds must contain the grid (the scenario's γ).
  std::optional<std::array<double, 2>> refine_alpha_bounds, refine_beta_bounds, refine_gamma1_bounds,
      refine_gamma2_bounds;
  std::int64_t refine_max_evaluations =
      RefinementOptions{}.max_evaluations;  ///< lower-level solves of the refinement (≥ 1)
  /// Refine the per-stage rule (hourly real-time pricing): every stage's α_t and β_t within the
  /// α and β bounds, 2T parameters, from the best grid point (α_t = α, β_t = β). The study rule
  /// only; needs `refine`. Default false: the scenario's rule's α, β (γ1, γ2).
  bool refine_per_stage = false;
  /// The regulator's constraints (leader/tariff_constraints.hpp), each optional: the answer is
  /// the best feasible grid point (and the refinement keeps only feasible points). The bills'
  /// flat tariff is the scenario's [baseline] flat_price, else the revenue-neutral price of the
  /// equilibrium at the scenario's own prices. The demand game G2 only.
  TariffConstraints constraints;
  /// "grid" (default: every grid point, today's search) or "exact": the leader's global optimum of
  /// U over a box of prices on G2 with the potential maximiser (docs/model.md 4.7a), for the
  /// study rule (α, β) and the per-stage rule (α_t, β_t, T problems of two parameters).
  std::string search = "grid";
  /// search = exact: {low, high} of α and β (per-stage: of every α_t, β_t). Default: the grid's
  /// range (settings `alpha`, `beta`, else [pricing.grid]), else the scenario's α (per-stage: the
  /// range of its α_t), likewise β.
  std::optional<std::array<double, 2>> exact_alpha_bounds, exact_beta_bounds;
  /// search = exact: stop when the upper bound is within this of the best U, relative to
  /// max(1, |U|) (> 0).
  double exact_tolerance = ExactPricingOptions{}.tolerance;
  /// search = exact: boxes explored at most per two-parameter problem (≥ 1).
  std::int64_t exact_max_boxes = ExactPricingOptions{}.max_boxes;
  /// Also lay the answer beside the flat tariff, the best time-of-use tariff, the scenario's own
  /// prices and (study rule) the per-stage rule at its exact optimum (app/tariff_comparison.hpp). G2 only.
  bool compare = false;
  /// compare: the blocks of the best time-of-use tariff, "1-7,8-17,18-24" (1-based stages, in order,
  /// covering every stage once). Unset: the scenario's own blocks when its rule is time-of-use,
  /// else night, day and evening, the horizon cut in three (leader/time_of_use_pricing.hpp).
  std::optional<std::string> compare_blocks;
  /// Price the same users without their batteries (Population::without_storage): against the
  /// scenario as given, what the batteries are worth to the leader (docs/value-of-storage.md).
  bool without_storage = false;
  /// The storage game's grid search: its journal, to save its state after its steps and to
  /// resume from one (leader/storage_pricing.hpp; the CLI keeps it in DIR.smg-journal). Not an
  /// option. Default: none.
  StoragePricingJournal journal;

  /// Throws SettingsError naming the field: "alpha", "beta" (empty, or a value ≤ 0 or not
  /// finite), "nashconv_tolerance" (≤ 0), "refine_*" (unknown method, inverted bounds, …), a
  /// lower-level or learn field.
  void validate() const;
  /// The grid these settings give on `scenario`.
  PricingGrid grid(const Scenario& scenario) const;
  /// The refinement's bounds on `scenario` (defaults resolved). Throws SettingsError when
  /// bounds do not contain the grid.
  RefinementOptions refinement_options(const Scenario& scenario) const;
  /// The exact search's options on `scenario` (the box resolved). Throws SettingsError on a bad box.
  ExactPricingOptions exact_options(const Scenario& scenario) const;
  /// The storage-game search's options on `scenario` (the seed resolved).
  StoragePricingOptions storage_options(const Scenario& scenario) const;
};

/// The options of smg price (app/option_table.hpp): the lower level's, learn's but its seed
/// (with price's defaults, pricing_learn_settings()), then price's own; not the grid axes and
/// bounds (lists) nor without_storage.
const OptionTable<PriceSettings>& price_options();

/// The refined point and its lower-level equilibrium (the certificate).
struct PriceRefinement {
  RefinementOptions options;
  RefinementResult search;
  std::optional<DemandGameSolution> demand;   ///< G2: with profiles (NE gap) and U
  std::optional<StorageEquilibrium> storage;  ///< G1: learned policy, NashConv, evaluation
  std::vector<ConstraintCheck> checks = {};   ///< G2 with constraints: each one at the refined point
  std::optional<RelaxationBound> bound = {};  ///< G1: `storage`'s NashConv bound, if bounded (PriceSettings::bound)
};

struct PriceResult {
  PricingGrid grid;
  PricingSearchResult search;                   ///< G2 (empty when `storage` is set)
  DemandGameOptions lower;                      ///< G2: the lower level's options, resolved
  std::optional<StoragePricingResult> storage;  ///< G1
  /// G1: the NashConv bound by information relaxation of the best grid point's policy, if bounded
  /// (PriceSettings::bound; the refined point's is PriceRefinement::bound), and its options.
  std::optional<RelaxationBound> bound;
  std::optional<RelaxationBoundOptions> bound_options;
  PricingGridEdge edge;                         ///< where the best grid point lies
  std::optional<PriceRefinement> refinement;    ///< unless refine = "none"
  /// search = exact: the optimum over the box (then `search` and `grid`'s points are empty).
  std::optional<ExactPricingResult> exact;
  bool without_storage = false;                 ///< priced without the users' batteries (PriceSettings)
  TariffConstraints constraints;                ///< as given (PriceSettings)
  std::optional<double> bills_flat_price;       ///< the flat price the bills are held against
  std::vector<TariffIndicators> comparison;     ///< with `compare` (PriceSettings)

  bool storage_game() const { return storage.has_value(); }
  bool exact_search() const { return exact.has_value(); }
  std::size_t best_index() const { return storage ? storage->best_index : search.best_index; }
  double best_payoff() const {
    return storage ? storage->best_point().leader_payoff : exact ? exact->leader_payoff : search.best().leader_payoff;
  }
};

/// `scenario` with its users' batteries taken away (Population::without_storage). Throws
/// smg::Error naming the file if no user has one.
Scenario without_storage(const Scenario& scenario);
/// The scenario `result` priced from `scenario`: itself, or without_storage(scenario).
Scenario priced_scenario(const Scenario& scenario, const PriceResult& result);
/// Its name: "NAME (without storage)" without batteries.
std::string priced_scenario_name(const Scenario& scenario, const PriceResult& result);

/// Throws smg::Error naming the scenario's file if it has no leader costs, or its storage
/// game is not valid (G1), or (without_storage) no user has a battery, or (search = exact) G2
/// does not apply; SettingsError on bad settings (search = exact with solver = fip or a
/// refinement), before any solving.
PriceResult price(const Scenario& scenario, const PriceSettings& settings = {}, const ProgressCallback& progress = {});

/// Whether price(scenario, settings) searches its grid on the storage game G1 (the search a
/// journal keeps, PriceSettings::journal); false also where price would refuse the run.
bool searches_storage_grid(const Scenario& scenario, const PriceSettings& settings);

}  // namespace smg::app
