#pragma once
// Solves G2 for a scenario and a pricing rule with the chosen solver, then evaluates
// the result: totals, prices, controllable generation, per-user values, the NE-gap
// certificate of every stage game and the leader's payoff.

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/demand_game/fip.hpp"
#include "smg/demand_game/potential_maximiser.hpp"
#include "smg/model/scenario.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

enum class DemandSolverKind { Potential, Fip };
inline constexpr EnumTable<DemandSolverKind, 2> kDemandSolverKinds{
    {{{DemandSolverKind::Potential, "potential"}, {DemandSolverKind::Fip, "fip"}}}};

struct DemandGameOptions {
  /// Potential maximiser (docs/model.md 4.3, default) or FIP (docs/model.md 4.1). For a rule not
  /// affine in D (two-tier) only FIP, which then runs as best-response dynamics of a general game.
  DemandSolverKind solver = DemandSolverKind::Potential;
  /// Per-user profiles, values and the NE-gap certificate. false: totals only, which
  /// the potential maximiser gets without a pass over the users (binary searches in the
  /// θ order and the few users between two demand levels). Default true.
  bool profiles = true;
  /// With profiles = false: the NE-gap certificate all the same (`ne_gap` and each stage game's),
  /// exact, by the evaluation pass's gap filter without storing demands or values, and only at
  /// the stage games whose threshold τ is not clear of a best-response bound (elsewhere every
  /// user's gain is exactly 0, as the full pass finds). The pricing search sets it, so that every
  /// grid point carries its certificate. Default false.
  bool certificate = false;
  FipOptions fip;
};

/// The most work one call may plan (in the basic steps of operations() below, a few to a
/// few dozen ns each): a run estimated above it is refused before it starts, not left to
/// run for hours without a word.
inline constexpr double kMaxSolveOperations = 1e11;

class DemandGameSolver {
 public:
  /// Sorts the users once; the scenario must outlive the solver.
  explicit DemandGameSolver(const Scenario& scenario);
  /// The potential maximiser's work shared by the processes of `group` (collective; docs/
  /// parallel.md): each sorts, counts and evaluates the users of its part (whole blocks of
  /// users, in rank order), and solve() is collective. Its solution is the serial run's, bit
  /// for bit, every process's profile holding its part of the users (DemandGameSolution::parts;
  /// demand_game/shared_profile.hpp brings them to rank 0). FIP, time-of-use and two-tier rules
  /// run whole on every process.
  DemandGameSolver(const Scenario& scenario, const ProcessGroup& group);

  /// Throws smg::Error if the pricing gives a payoff out of range, if the solver does not fit the
  /// rule (require_solver_fits_rule), or if the estimated work exceeds kMaxSolveOperations.
  DemandGameSolution solve(const PricingRule& pricing, const DemandGameOptions& options) const;
  const std::vector<double>& reach_probabilities() const { return reach_; }
  /// The potential maximiser over the scenario's users (totals of single stage games).
  const PotentialMaximiser& maximiser() const { return maximiser_; }
  /// Estimated basic steps of solve(): per stage game, the potential maximiser's search
  /// (PotentialMaximiser::operations) and, with profiles, 2n more (with only the certificate, the
  /// search for τ but not the pass, which runs only where τ is not clear of a bound). FIP's iterations are not
  /// known beforehand (it reports progress instead): 0.
  double operations(const DemandGameOptions& options) const;

 private:
  /// Writes the profile (from the maximiser's thresholds, or FIP's demands when there are
  /// none) with the values, potentials and NE gaps, in one pass over blocks of users.
  void evaluate_profiles(DemandGameSolution& solution, const std::vector<PotentialMaximiser::Threshold>& thresholds,
                         const std::vector<std::int32_t>& fip_demands) const;

  /// The certificate alone (DemandGameOptions::certificate): each stage game's NE gap as
  /// evaluate_profiles finds it, without storing the profile.
  void evaluate_gaps(DemandGameSolution& solution, const std::vector<PotentialMaximiser::Threshold>& thresholds,
                     const std::vector<std::int32_t>& fip_demands) const;

  /// The same for a rule not affine in D (best-response dynamics' profile): values and the exact
  /// NE gap of every stage game under the rule's own price; no potential.
  void evaluate_general_profiles(DemandGameSolution& solution, const std::vector<std::int32_t>& demands) const;

  /// The processes' parts of the users: whole blocks of the evaluation pass, in rank order.
  std::vector<ProcessPart> parts_;
  const Scenario& scenario_;
  const ProcessGroup* group_;
  PotentialMaximiser maximiser_;
  std::vector<double> reach_;                         // from p¹
  double max_total_demand_ = 0, max_own_demand_ = 0;  // Σ dmax, max dmax: payoff range checks
  double units_ = 0;                                  // U = Σ (dmax − dmin)
  double largest_theta_ = 0;                          // max θ (≥ 0): the NE-gap filter's margin
  std::int32_t largest_dmax_ = 0;                     // max dmax (≥ 0)
};

/// Throws smg::Error naming "solver" if `solver` needs what `pricing` lacks: the potential maximiser
/// needs an exact potential game, so a rule not affine in D (two-tier) takes "fip" only.
void require_solver_fits_rule(const PricingRule& pricing, DemandSolverKind solver);

/// kDemandSolverKinds.parse(name, "solver"): "potential" | "fip".
DemandSolverKind parse_solver_kind(const std::string& name);

}  // namespace smg
