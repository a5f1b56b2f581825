#pragma once
// Solves G2 for a scenario and a pricing rule with the chosen solver, then evaluates
// the result: totals, prices, controllable generation, per-user values, the NE-gap
// certificate of every stage game and the leader's payoff.

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/demand_game/fip.hpp"
#include "smg/demand_game/potential_maximiser.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

enum class DemandSolverKind { Potential, Fip };

struct DemandGameOptions {
  /// Potential maximiser (SPEC 4.3, default) or FIP (SPEC 4.1).
  DemandSolverKind solver = DemandSolverKind::Potential;
  /// Per-user profiles, values and the NE-gap certificate. false: totals only, which
  /// the potential maximiser gets without a pass over the users (binary searches in the
  /// θ order and the few users between two demand levels). Default true.
  bool profiles = true;
  FipOptions fip;
};

class DemandGameSolver {
 public:
  /// Sorts the users once; the scenario must outlive the solver.
  explicit DemandGameSolver(const Scenario& scenario);

  DemandGameSolution solve(const PricingRule& pricing, const DemandGameOptions& options) const;
  const std::vector<double>& reach_probabilities() const { return reach_; }

 private:
  /// Writes the profile (from the maximiser's thresholds, or FIP's demands when there are
  /// none) with the values, potentials and NE gaps, in one pass over blocks of users.
  void evaluate_profiles(DemandGameSolution& solution, const std::vector<PotentialMaximiser::Threshold>& thresholds,
                         const std::vector<std::int32_t>& fip_demands) const;

  const Scenario& scenario_;
  PotentialMaximiser maximiser_;
  std::vector<double> reach_;  // from p¹
};

DemandSolverKind parse_solver_kind(const std::string& name);  // "potential" | "fip"

}  // namespace smg
