#pragma once
// A validated model of docs/model.md section 2: the renewable chain, the pricing rule, the leader's
// costs, an optional pricing grid and the users. Built by inputs/scenario_file from a file,
// or directly in code (tests, benchmarks).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/model/leader_costs.hpp"
#include "smg/model/population.hpp"
#include "smg/model/pricing_rule.hpp"
#include "smg/renewables/renewable_chain.hpp"

namespace smg {

class Error;

/// The (α, β) grid of the leader's pricing search (docs/model.md 4.7); γ stays as in `pricing`.
struct PricingGrid {
  std::vector<double> alpha;
  std::vector<double> beta;
};

/// Lower-level solver settings a scenario may carry (the CLI can override them).
struct SolverSettings {
  std::string method = "potential";         ///< "potential" or "fip"
  std::uint64_t seed = 1;                   ///< FIP random start
  double tolerance = 1e-9;                  ///< FIP stops when max ΔV ≤ tolerance
  std::int64_t max_iterations = 1'000'000;  ///< FIP K_max
};

/// What the scenario's numbers are measured in ([units]), for axes and tables; an empty name
/// means not given ("units of the scenario"). Prices are money per energy.
struct Units {
  std::string energy;        ///< e.g. "kWh"
  std::string money;         ///< e.g. "EUR"
  std::string stage_length;  ///< e.g. "1 h"
};

struct Scenario {
  std::string name;
  std::string source;         ///< where it was read from (a file name), for messages; may be empty
  std::string source_sha256;  ///< SHA-256 of the text it was read from (hex); empty when built in code
  RenewableChain chain;
  PricingRule pricing;
  std::optional<LeaderCosts> leader;
  std::optional<PricingGrid> grid;
  SolverSettings solver;
  Population users;
  Units units;
  /// The flat price of the demand-response baseline ([baseline] flat_price); unset: the
  /// revenue-neutral one (leader/flat_tariff.hpp).
  std::optional<double> baseline_flat_price;

  std::size_t users_count() const { return users.size(); }

  /// Checks what only the whole model can tell: n·e + γ1 > 0 and e + γ2 > 0 at every
  /// stage game (so that a(e) and b(e) are defined). Throws smg::Error.
  void validate() const;
};

/// Where an error on `key` is in the scenario's file: "file:line: " for a [[users]] group's key
/// ("users[1]", "users[1].cmax": the line of its table), "file: " else, "" without a file.
std::string scenario_place(const Scenario& scenario, const std::string& key);

/// Rethrows the smg::Error being handled (call it inside a catch block) with the place of its
/// key in the scenario's file in front (scenario_place), as one message; unchanged when the
/// scenario has no source or the error is an InternalError. Every check made after reading
/// on a scenario (the storage game's limits, the demand game's lift) goes through it, so that
/// every command names the file and line alike.
[[noreturn]] void rethrow_at_scenario_place(const Scenario& scenario, const Error& e);

/// Checks that `pricing` gives defined a(e), b(e) at every (t, ω) of `chain` for n users.
void validate_pricing_on_chain(const PricingRule& pricing, const RenewableChain& chain, std::size_t n,
                               const std::string& key = "pricing");

/// Checks that every payoff stays finite at `pricing`: at every stage game the price at the
/// largest total demand `max_total` (Σ dmax) times the largest own demand `max_own`, and
/// the leader's stage payoff (if `leader`), within kMaxPayoff. Throws smg::Error naming the
/// parameter (key + ".alpha", "leader.penalty", …) with the numbers.
void validate_payoff_range(const PricingRule& pricing, const RenewableChain& chain, std::size_t n, double max_total,
                           double max_own, const LeaderCosts* leader, const std::string& key = "pricing");

/// validate_payoff_range at `pricing` with `scenario`'s chain, users (Σ dmax, the largest dmax)
/// and leader: what every price the scenario is solved at must pass.
void validate_payoff_range(const Scenario& scenario, const PricingRule& pricing, const std::string& key = "pricing");

}  // namespace smg
