#include "smg/results/solution_table.hpp"

#include <sstream>

#include <fmt/format.h>

namespace smg {
std::string scenario_heading(const Scenario& scenario) {
  return fmt::format("{}: {} users, {} stages x {} renewable levels\n",
                     scenario.name.empty() ? "scenario" : scenario.name, scenario.users_count(),
                     scenario.chain.stages(), scenario.chain.levels());
}

void write_stage_rows(std::ostream& out, const DemandGameSolution& s) {
  out << fmt::format("{:>4} {:>6} {:>8} {:>10} {:>8} {:>12} {:>10} {:>13} {:>9}\n", "t", "level", "omega", "e", "Pr(e)",
                     "demand", "price", "controllable", "NE gap");
  for (const StageOutcome& o : s.outcomes)
    out << fmt::format("{:>4} {:>6} {:>8.6g} {:>10.8g} {:>8.4f} {:>12.10g} {:>10.6f} {:>13.10g} {:>9}\n", o.t + 1,
                       o.level + 1, o.omega, o.e, o.probability, o.total_demand, o.price, o.controllable,
                       o.ne_gap ? fmt::format("{:.2g}", *o.ne_gap) : std::string("-"));
}

void write_solution_table(std::ostream& out, const Scenario& scenario, const DemandGameSolution& s) {
  out << scenario_heading(scenario);
  out << fmt::format("pricing: {}\n", s.pricing.summary());
  out << fmt::format("solver: {} ({})\n\n", s.solver, s.selection);
  write_stage_rows(out, s);
  out << '\n';
  if (s.ne_gap) out << fmt::format("NE gap (max over all stage games): {:.3g}\n", *s.ne_gap);
  if (s.expected_potential) out << fmt::format("expected potential: {:.6f}\n", *s.expected_potential);
  if (s.leader_payoff) out << fmt::format("leader payoff U: {:.6f}\n", *s.leader_payoff);
  if (s.fip)
    out << fmt::format("FIP: {} iterations, {}\n", s.fip->iterations, s.fip->converged ? "converged" : "NOT converged");
  if (s.storage_nashconv)
    out << fmt::format(
        "storage: lifted to the storage game as a(t, e, b) = (d*(t, e), d*(t, e) + b); NashConv in G1 = {:.3g} per "
        "user, {:.3g} summed over users ({})\n",
        s.storage_nashconv->mean_per_user, s.storage_nashconv->sum_over_users, s.storage_nashconv->method);
}

std::string grid_edge_warning(const PricingGridEdge& edge) {
  if (!edge.any()) return "";
  return fmt::format(
      "warning: the best point lies on the grid's edge ({}); the leader's best price may lie beyond it: extend the "
      "grid\n",
      edge.describe());
}

void write_pricing_table(std::ostream& out, const Scenario& scenario, const PricingSearchResult& r) {
  out << scenario_heading(scenario);
  out << fmt::format("leader payoff U over the pricing grid (gamma1 = {}, gamma2 = {}, lower level: {})\n\n",
                     scenario.pricing.gamma1, scenario.pricing.gamma2, r.solver);
  std::vector<double> betas;
  for (const PricingGridPoint& p : r.grid)
    if (p.alpha == r.grid.front().alpha) betas.push_back(p.beta);
  out << fmt::format("{:>10}", "alpha\\beta");
  for (double b : betas) out << fmt::format(" {:>14.8g}", b);
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    if (k % betas.size() == 0) out << fmt::format("\n{:>10.6g}", r.grid[k].alpha);
    out << fmt::format(" {:>13.8g}{}", r.grid[k].leader_payoff, k == r.best_index ? "*" : " ");
  }
  const PricingGridPoint& best = r.best();
  out << fmt::format("\n\nbest: alpha = {}, beta = {}, U = {:.6f}", best.alpha, best.beta, best.leader_payoff);
  if (best.ne_gap) out << fmt::format(" (NE gap {:.3g})", *best.ne_gap);
  out << '\n';
  out << grid_edge_warning(best_on_grid_edge(r));
  if (r.best_solution) {
    out << "\nequilibrium at the best prices:\n";
    write_stage_rows(out, *r.best_solution);
  }
}

std::string solution_table(const Scenario& scenario, const DemandGameSolution& solution) {
  std::ostringstream out;
  write_solution_table(out, scenario, solution);
  return std::move(out).str();
}

std::string pricing_table(const Scenario& scenario, const PricingSearchResult& result) {
  std::ostringstream out;
  write_pricing_table(out, scenario, result);
  return std::move(out).str();
}

}  // namespace smg
