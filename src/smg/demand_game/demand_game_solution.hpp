#pragma once
// The result of solving the demand game G2 (docs/model.md 3.4): one stage Nash equilibrium per
// (t, e), with its evidence (NE gap certificate, selection used) and what follows from it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/demand_game/demand_profile.hpp"
#include "smg/demand_game/fip.hpp"
#include "smg/model/pricing_rule.hpp"
#include "smg/util/large_buffer.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

/// One stage game (t, ω) of the solution.
struct StageOutcome {
  int t = 0;      ///< 0-based stage
  int level = 0;  ///< index into the error levels
  double omega = 0, e = 0;
  double probability = 0;                                ///< Pr(e^t = e) from p¹
  double a = 0, b = 0;                                   ///< price slope and intercept
  double total_demand = 0, price = 0, controllable = 0;  ///< D, P(D, e), D − e
  std::optional<double> potential;                       ///< φ at the profile (with profiles only)
  std::optional<double> ne_gap;                          ///< largest unilateral gain (with profiles only)
};

struct DemandGameSolution {
  PricingRule pricing;
  /// "potential", "fip", "separable" (time-of-use: every user answers alone) or "best-response dynamics
  /// (general game)" (a rule not affine in D: no potential, so `potential`, `expected_potential` unset)
  std::string solver;
  std::string selection;  ///< which equilibrium was selected, in words
  std::size_t users = 0;
  int stages = 0, levels = 0;
  std::vector<StageOutcome> outcomes;  ///< s = t·L + level

  /// Per-user demands d*(t, e), stage-major (s·n + i); empty when solved for totals only.
  DemandProfile demands;
  /// V̂_i = Σ_{t,e} Pr(t, e)·g_i(e, d*(t, e)); empty when solved for totals only.
  LargeBuffer<double> values;
  /// Max NE gap over all stage games (the certificate); absent for totals only.
  std::optional<double> ne_gap;
  std::optional<double> expected_potential;  ///< Σ Pr·φ
  /// U (docs/model.md 2.3), if the scenario has leader costs; set by whoever evaluates the leader
  /// (leader/leader_payoff.hpp), not by the solver.
  std::optional<double> leader_payoff;
  std::optional<FipTrace> fip;
  /// With storage: NashConv of the lifted equilibrium in the storage game G1 and the best
  /// response class that computed it (set by whoever evaluated the lift, e.g. `smg solve`).
  struct StorageCertificate {
    double sum_over_users = 0;  ///< NashConv summed over users (OpenSpiel's nash_conv)
    double mean_per_user = 0;   ///< NashConv per user (docs/model.md 2.5)
    std::string method;
  };
  std::optional<StorageCertificate> storage_nashconv;
  double seconds = 0;

  /// Across processes (DemandGameSolver with a group of more than one, the potential
  /// maximiser): the processes' parts of the users in rank order, and `demands` (stage-major,
  /// s·m + j for this part's m users) and `values` hold this process's part only
  /// (demand_game/shared_profile.hpp reads them all). Empty when this process holds every user.
  std::vector<ProcessPart> parts;
  const ProcessGroup* group = nullptr;  ///< the processes of `parts`
  bool profiles_shared() const { return !parts.empty(); }

  bool has_profiles() const { return !demands.empty() || profiles_shared(); }
  std::int32_t demand(int s, std::size_t i) const { return demands(static_cast<std::size_t>(s), i); }
  /// One line: solver, selection, NE gap, U, time.
  std::string brief_report() const;
};

}  // namespace smg
