#include "smg/leader/tariff_constraints.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "smg/leader/indicators.hpp"
#include "smg/util/error.hpp"
#include "smg/util/packet.hpp"

namespace smg {

std::vector<std::pair<std::string, double>> TariffConstraints::given() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [field, v] : {std::pair{"revenue_min", revenue_min}, std::pair{"revenue_max", revenue_max},
                                 std::pair{"bill_increase_max", bill_increase_max}, std::pair{"price_cap", price_cap},
                                 std::pair{"peak_cap", peak_cap}})
    if (v) out.emplace_back(field, *v);
  return out;
}

void TariffConstraints::validate() const {
  for (const auto& [field, v] : {std::pair{"revenue_min", revenue_min}, std::pair{"revenue_max", revenue_max}})
    if (v && !std::isfinite(*v)) throw SettingsError(field, fmt::format("is {}; give a finite amount of money", *v));
  if (revenue_min && revenue_max && *revenue_min > *revenue_max)
    throw SettingsError("revenue_min", fmt::format("{} is above revenue_max = {}; the bounds are inverted",
                                                   *revenue_min, *revenue_max));
  if (bill_increase_max && !(std::isfinite(*bill_increase_max) && *bill_increase_max >= 0))
    throw SettingsError("bill_increase_max",
                        fmt::format("is {}; give a fraction ≥ 0 (0.05: every group's bill at most 5 % above its "
                                    "bill under the flat tariff)",
                                    *bill_increase_max));
  for (const auto& [field, v] : {std::pair{"price_cap", price_cap}, std::pair{"peak_cap", peak_cap}})
    if (v && !(std::isfinite(*v) && *v > 0)) throw SettingsError(field, fmt::format("is {}; must be > 0", *v));
}

namespace {

/// value ≤ limit (upper) or value ≥ limit (lower), with the relative tolerance.
ConstraintCheck check(std::string name, double value, double limit, bool upper) {
  const double slack = upper ? limit - value : value - limit;
  return {std::move(name), value, limit, slack >= -kConstraintTolerance * std::max(1.0, std::abs(limit)), slack};
}

}  // namespace

std::vector<ConstraintCheck> check_constraints(const TariffConstraints& c, const DemandResponseIndicators& r,
                                               double top_price, const std::vector<GroupBill>& bills,
                                               const std::vector<GroupBill>& flat_bills) {
  std::vector<ConstraintCheck> out;
  if (!c.any()) return out;
  SMG_CHECK(r.revenue.has_value() || !(c.revenue_min || c.revenue_max), "revenue constraints without a revenue");
  if (c.revenue_min) out.push_back(check("revenue_min", *r.revenue, *c.revenue_min, false));
  if (c.revenue_max) out.push_back(check("revenue_max", *r.revenue, *c.revenue_max, true));
  if (c.bill_increase_max) {
    SMG_CHECK(bills.size() == flat_bills.size() && !bills.empty(), "{} groups' bills against {} under flat",
              bills.size(), flat_bills.size());
    for (std::size_t k = 0; k < bills.size(); ++k)
      out.push_back(check(fmt::format("bill_increase_max[{}]", bills[k].group), bills[k].per_user(),
                          (1 + *c.bill_increase_max) * flat_bills[k].per_user(), true));
  }
  if (c.price_cap) out.push_back(check("price_cap", top_price, *c.price_cap, true));
  if (c.peak_cap) out.push_back(check("peak_cap", r.peak_demand, *c.peak_cap, true));
  return out;
}

std::vector<ConstraintCheck> check_constraints(const TariffConstraints& c, const std::vector<StageOutcome>& outcomes,
                                               int stages, const std::vector<GroupBill>& bills,
                                               const std::vector<GroupBill>& flat_bills) {
  if (!c.any()) return {};
  double top = 0;  // the largest price of a reachable stage game
  for (const StageOutcome& o : outcomes)
    if (o.probability > 0) top = std::max(top, o.price);
  return check_constraints(c, demand_response_indicators(outcomes, stages, std::nullopt, std::nullopt), top, bills,
                           flat_bills);
}

bool feasible(const std::vector<ConstraintCheck>& checks) {
  return std::all_of(checks.begin(), checks.end(), [](const ConstraintCheck& c) { return c.holds; });
}

ConstraintMiss largest_miss(const std::vector<ConstraintCheck>& checks) {
  ConstraintMiss miss;
  for (const ConstraintCheck& c : checks)
    if (!c.holds && -c.relative_slack() > miss.by)
      miss = {-c.relative_slack(), fmt::format("{} is {:.6g} against its limit {:.6g}", c.name, c.value, c.limit)};
  return miss;
}

void pack(PacketWriter& out, const ConstraintCheck& c) { out.put_fields(c.name, c.value, c.limit, c.holds, c.slack); }
void unpack(PacketReader& in, ConstraintCheck& c) { in.get_fields(c.name, c.value, c.limit, c.holds, c.slack); }

}  // namespace smg
