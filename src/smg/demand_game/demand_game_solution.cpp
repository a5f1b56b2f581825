#include "smg/demand_game/demand_game_solution.hpp"

#include <fmt/format.h>

namespace smg {

std::string DemandGameSolution::brief_report() const {
  std::string report =
      fmt::format("G2 solved by {} for {} users, {} stage games: {}", solver, users, outcomes.size(), selection);
  if (ne_gap) report += fmt::format(", NE gap {:.3g}", *ne_gap);
  if (leader_payoff) report += fmt::format(", leader payoff U = {:.6f}", *leader_payoff);
  if (fip) report += fmt::format(", {} FIP iterations", fip->iterations);
  return report + fmt::format(", {:.3f} s", seconds);
}

}  // namespace smg
