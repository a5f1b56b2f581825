#include "smg/leader/tariff_constraints.hpp"

#include <gtest/gtest.h>

#include "smg/util/error.hpp"

namespace smg {
namespace {

StageOutcome outcome(int t, double probability, double demand, double price) {
  StageOutcome o;
  o.t = t;
  o.probability = probability;
  o.total_demand = demand;
  o.price = price;
  return o;
}

// Two stages × two levels: E[D^1] = 0.5·10 + 0.5·6 = 8, E[D^2] = 4 (the level of Pr 0 has the
// highest price, 9, and does not count for the cap); revenue 0.5·20 + 0.5·6 + 4·1.5 = 19.
const std::vector<StageOutcome> kOutcomes = {outcome(0, 0.5, 10, 2), outcome(0, 0.5, 6, 1), outcome(1, 1, 4, 1.5),
                                             outcome(1, 0, 1, 9)};

const ConstraintCheck& named(const std::vector<ConstraintCheck>& checks, const std::string& name) {
  for (const ConstraintCheck& c : checks)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

TEST(TariffConstraints, EachHoldsOrNotByItsHandComputedValue) {
  TariffConstraints c;
  c.revenue_min = 19;  // exactly the revenue: holds, slack 0
  c.revenue_max = 18.5;
  c.price_cap = 2;     // the reachable top price is 2 (9 is unreachable)
  c.peak_cap = 7.5;    // the peak is 8
  const std::vector<ConstraintCheck> checks = check_constraints(c, kOutcomes, 2, {}, {});
  ASSERT_EQ(checks.size(), 4u);
  EXPECT_TRUE(named(checks, "revenue_min").holds);
  EXPECT_DOUBLE_EQ(named(checks, "revenue_min").value, 19);
  EXPECT_DOUBLE_EQ(named(checks, "revenue_min").slack, 0);
  EXPECT_FALSE(named(checks, "revenue_max").holds);
  EXPECT_DOUBLE_EQ(named(checks, "revenue_max").slack, -0.5);
  EXPECT_TRUE(named(checks, "price_cap").holds);
  EXPECT_DOUBLE_EQ(named(checks, "price_cap").value, 2);
  EXPECT_FALSE(named(checks, "peak_cap").holds);
  EXPECT_DOUBLE_EQ(named(checks, "peak_cap").value, 8);
  EXPECT_FALSE(feasible(checks));
  c.revenue_max.reset();
  c.peak_cap = 8;
  EXPECT_TRUE(feasible(check_constraints(c, kOutcomes, 2, {}, {})));
  EXPECT_TRUE(check_constraints({}, kOutcomes, 2, {}, {}).empty()) << "no constraint, nothing to check";
}

TEST(TariffConstraints, BillsAreEachGroupsAgainstItsFlatBill) {
  TariffConstraints c;
  c.bill_increase_max = 0.1;
  const std::vector<GroupBill> bills = {{"users[0]", 2, 22}, {"users[1]", 4, 44.5}};
  const std::vector<GroupBill> flat = {{"users[0]", 2, 20}, {"users[1]", 4, 40}};
  const std::vector<ConstraintCheck> checks = check_constraints(c, kOutcomes, 2, bills, flat);
  ASSERT_EQ(checks.size(), 2u);
  // users[0]: 11 per user against at most 1.1·10 = 11: holds (at the limit); users[1]: 11.125 > 11.
  EXPECT_EQ(checks[0].name, "bill_increase_max[users[0]]");
  EXPECT_TRUE(checks[0].holds);
  EXPECT_DOUBLE_EQ(checks[0].limit, 11);
  EXPECT_FALSE(checks[1].holds);
  EXPECT_DOUBLE_EQ(checks[1].value, 11.125);
  EXPECT_TRUE(c.needs_profiles());
}

TEST(TariffConstraints, BadValuesNameTheirField) {
  auto field_of = [](const TariffConstraints& c) {
    try {
      c.validate();
    } catch (const SettingsError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TariffConstraints inverted;
  inverted.revenue_min = 5;
  inverted.revenue_max = 4;
  EXPECT_NE(field_of(inverted).find("revenue_min"), std::string::npos);
  EXPECT_NE(field_of(inverted).find("inverted"), std::string::npos);
  TariffConstraints negative;
  negative.bill_increase_max = -0.1;
  EXPECT_NE(field_of(negative).find("bill_increase_max"), std::string::npos);
  TariffConstraints zero_cap;
  zero_cap.price_cap = 0;
  EXPECT_NE(field_of(zero_cap).find("price_cap"), std::string::npos);
  TariffConstraints nan_peak;
  nan_peak.peak_cap = std::nan("");
  EXPECT_NE(field_of(nan_peak).find("peak_cap"), std::string::npos);
  EXPECT_EQ(field_of(TariffConstraints{}), "");
}

}  // namespace
}  // namespace smg
