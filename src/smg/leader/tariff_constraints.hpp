#pragma once
// The constraints a regulator or a retailer puts on the leader's tariff (issue 21 §2), each
// optional, checked on a tariff's outcome (its stage games and, for bills, its users' demands):
//   revenue      revenue_min ≤ E[Σ_t P^t·D^t] ≤ revenue_max                  (money)
//   bills        every [[users]] group's bill per user ≤ (1 + bill_increase_max) × its bill
//                under the flat tariff (leader/bills.hpp): nobody pays more than x % extra
//   price cap    P(t, e) ≤ price_cap at every reachable stage game (Pr(t, e) > 0)  (money/energy)
//   peak cap     max_t E[D^t] ≤ peak_cap                                     (energy)
// A point is feasible when every given constraint holds (within kConstraintTolerance of its
// limit, relative); the leader's search keeps the best feasible point.

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/bills.hpp"
#include "smg/leader/indicators.hpp"

namespace smg {

/// Relative slack a constraint may be violated by and still hold (rounding of the sums).
inline constexpr double kConstraintTolerance = 1e-9;

struct TariffConstraints {
  std::optional<double> revenue_min, revenue_max;  ///< money
  std::optional<double> bill_increase_max;         ///< ≥ 0, a fraction: 0.05 is "at most 5 % above flat"
  std::optional<double> price_cap;                 ///< > 0, money per energy
  std::optional<double> peak_cap;                  ///< > 0, energy

  bool any() const { return revenue_min || revenue_max || bill_increase_max || price_cap || peak_cap; }
  /// The constraints given, as (field, value), in the order above.
  std::vector<std::pair<std::string, double>> given() const;
  /// Whether checking needs the users' demands (the bills), not only the stage games' totals.
  bool needs_profiles() const { return bill_increase_max.has_value(); }
  /// Throws SettingsError naming the field ("revenue_min", …): a value not finite or out of
  /// range, or revenue_min > revenue_max.
  void validate() const;
};

/// One constraint at one tariff: its value, its limit, and whether it holds.
struct ConstraintCheck {
  std::string name;  ///< "revenue_min", "revenue_max", "bill_increase_max[users[1]]", "price_cap", "peak_cap"
  double value = 0;  ///< the tariff's: revenue, the group's bill, the largest reachable price, the peak
  double limit = 0;  ///< what it may be at most (at least, for revenue_min)
  bool holds = true;
  /// How far the value is inside its limit (≥ 0 holds), in the value's units.
  double slack = 0;
  /// The slack relative to the limit's size, slack / max(1, |limit|): comparable between constraints.
  double relative_slack() const { return slack / std::max(1.0, std::abs(limit)); }
};

/// Every given constraint at a tariff whose indicators are `indicators` (revenue, peak) and whose
/// highest price at a reachable stage game is `top_price`; `bills` and `flat_bills` the groups'
/// bills under it and under the flat tariff (needed, same groups, when bill_increase_max is
/// given; SMG_CHECK otherwise). The storage game's tariffs are checked so, on their evaluation's
/// expectations (E[P | t, e] for the price cap: a mixed policy's price is random).
std::vector<ConstraintCheck> check_constraints(const TariffConstraints& constraints,
                                               const DemandResponseIndicators& indicators, double top_price,
                                               const std::vector<GroupBill>& bills,
                                               const std::vector<GroupBill>& flat_bills);

/// Every given constraint at a tariff with outcomes `outcomes` over `stages` stages; `bills`
/// and `flat_bills` the groups' bills under it and under the flat tariff (needed, same groups,
/// when bill_increase_max is given; SMG_CHECK otherwise).
std::vector<ConstraintCheck> check_constraints(const TariffConstraints& constraints,
                                               const std::vector<StageOutcome>& outcomes, int stages,
                                               const std::vector<GroupBill>& bills,
                                               const std::vector<GroupBill>& flat_bills);

/// Whether every check holds.
bool feasible(const std::vector<ConstraintCheck>& checks);

/// "name is value against its limit limit" of the check missed by the most (relative), and by
/// how much (its −relative_slack, 0 when every check holds).
struct ConstraintMiss {
  double by = 0;
  std::string what;
};
ConstraintMiss largest_miss(const std::vector<ConstraintCheck>& checks);

class PacketWriter;
class PacketReader;
void pack(PacketWriter& out, const ConstraintCheck& c);
void unpack(PacketReader& in, ConstraintCheck& c);

}  // namespace smg
