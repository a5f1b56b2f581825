#pragma once
// Evaluation of a strategy profile of the storage game G1 (docs/model.md 4.6): the value V_i of a
// member of every class i, the leader's U and expected demand and price per stage game.
// Costs are per class (m classes), not per user. Three methods:
//   lattice     exact when every class's demand distribution at (t, e) does not depend on
//               its storage level (e.g. a lifted G2 equilibrium); O(m·T·L·(L·B + A));
//   path tree   exact on the tree of renewable-path prefixes, carrying per node and class a
//               distribution over b (users are independent given the path);
//   monte carlo renewable paths sampled (seeded); along each path the same exact
//               per-class computation, so only the path is random; standard errors reported.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

enum class EvaluationMethod { Auto, Lattice, PathTree, MonteCarlo };
inline constexpr EnumTable<EvaluationMethod, 4> kEvaluationMethods{{{{EvaluationMethod::Auto, "auto"},
                                                                     {EvaluationMethod::Lattice, "lattice"},
                                                                     {EvaluationMethod::PathTree, "tree"},
                                                                     {EvaluationMethod::MonteCarlo, "montecarlo"}}}};

/// "auto", "lattice", "tree", "montecarlo"; throws smg::Error naming `option` otherwise.
EvaluationMethod parse_evaluation_method(const std::string& name, const std::string& option = "method");
std::string to_string(EvaluationMethod method);

struct EvaluationOptions {
  /// Auto (default): lattice when it is exact, else the path tree when it has at most
  /// `node_limit` nodes, else Monte Carlo.
  EvaluationMethod method = EvaluationMethod::Auto;
  /// Largest path tree (positive-probability nodes) evaluated exactly. Default 10^6.
  std::uint64_t node_limit = 1'000'000;
  /// Monte Carlo paths: 0 (default) chooses the count, in batches of 128 paths, until the standard
  /// errors of U (if the game has leader costs) and of the users' mean value are at most
  /// `relative_error` of their magnitudes, at most `max_samples`; a count ≥ 2 draws exactly that many.
  std::int64_t samples = 0;
  double relative_error = 1e-3;       ///< in (0, 1)
  std::int64_t max_samples = 10'000;  ///< ≥ 128, the cap of a chosen count
  std::uint64_t seed = 1;

  /// Throws SettingsError naming the field (samples, relative_error, max_samples, node_limit).
  void validate() const;
};

/// How the Monte Carlo paths were counted.
struct MonteCarloSampling {
  bool chosen = false;           ///< false: a fixed count; true: chosen for the target
  double relative_error = 0;     ///< the target, when chosen
  std::int64_t max_samples = 0;  ///< the cap, when chosen
  bool reached = false;          ///< the target was met (within the cap)
};

/// Expected outcome of one stage game (t, l) under the profile.
struct StageExpectation {
  int t = 0, level = 0;
  double e = 0;
  double probability = 0;   ///< Pr(e^t = e)
  double total_demand = 0;  ///< E[D^t | e^t = e] (0 where Pr = 0 or, Monte Carlo, not visited)
  double price = 0;         ///< E[P(D^t, e) | e^t = e] (P(0, e) where total_demand is 0 by convention)
};

/// The aggregator's sales over the horizon under the profile (docs/model.md 4.6), with D_t the
/// users' total demand and D̄_t = E[D_t | e¹..e^t] its mean given the renewable path (the users
/// are independent given the path):
///   revenue       E[Σ_t P_t·D_t] = E[Σ_t a·(Var[D_t | path] + D̄_t²) + b·D̄_t]
///   surplus       E[Σ_t max(0, e_t − D̄_t)]: renewable energy the users do not take
///   controllable  E[Σ_t max(0, D̄_t − e_t)]: energy bought from controllable generation
///   spread        ½·E[Σ_t sd(D_t | path)]: the users' own randomness (mixed actions, storage
///                 lotteries) moves D_t about D̄_t, and E[Σ_t max(0, e_t − D_t)] lies in
///                 [surplus, surplus + spread], E[Σ_t max(0, D_t − e_t)] in [controllable,
///                 controllable + spread] (max(0, y) = (y + |y|)/2 and E|D − D̄| ≤ sd).
/// Surplus and controllable energy differ by the expected load: controllable − surplus = E[Σ_t D_t − e_t].
struct SalesTotals {
  double revenue = 0, surplus = 0, controllable = 0, spread = 0;
};

struct ProfileEvaluation {
  EvaluationMethod method = EvaluationMethod::Lattice;  ///< the one used
  bool exact = true;                                    ///< false for Monte Carlo
  std::vector<double> values;                           ///< V_i of a member of class i
  std::vector<double> value_standard_errors;            ///< Monte Carlo only, per class
  /// A member of class i's expected bill E[Σ_t P^t·d_i^t] (money; leader/bills.hpp), per class.
  std::vector<double> bills;
  std::vector<double> bill_standard_errors;  ///< Monte Carlo only, per class
  std::optional<double> leader_payoff;                  ///< U, if the game has leader costs
  std::optional<double> leader_standard_error;
  std::vector<StageExpectation> stages;  ///< s = t·L + l (Monte Carlo: visited ones estimated)
  SalesTotals sales;
  std::optional<SalesTotals> sales_standard_errors;  ///< Monte Carlo only
  std::uint64_t nodes = 0;                           ///< path-tree nodes or Monte Carlo samples
  MonteCarloSampling sampling;                       ///< Monte Carlo only
  double seconds = 0;
};

/// Evaluates `policy` by `options.method`. Throws smg::Error if the method asked for cannot
/// be used (lattice not exact, tree above the node limit). On a window of the game
/// (StorageGame::window: each process its classes, the windows tiling the game in rank order)
/// a collective with the whole game's bits: values and bills per class are the window's, the
/// rest the whole game's; lattice and Monte Carlo only (the path tree evaluates whole games).
ProfileEvaluation evaluate_profile(const StorageGame& game, const Policy& policy,
                                   const EvaluationOptions& options = {});

/// Collective: an evaluation of a process's window (evaluate_profile, the windows cut by `shards`)
/// made whole: every class's values, bills and their standard errors to every process, in class
/// order (n numbers each; the rest of an evaluation is the whole game's already).
void share_class_evaluation(const ProcessGroup& group, const ClassShards& shards, ProfileEvaluation& evaluation);

/// True when every class's demand distribution at every (t, l) is the same at all its
/// storage levels (within 1e-12), so that the (t, e) lattice is exact. On a window: of every
/// process's classes (a collective).
bool demands_depend_only_on_stage(const StorageGame& game, const Policy& policy);

}  // namespace smg
