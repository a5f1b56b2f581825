#include "smg/leader/bills.hpp"

#include <gtest/gtest.h>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/indicators.hpp"

namespace smg {
namespace {

// Two groups (two and three users) on two stages × three levels.
const char* const kTwoGroups = R"(
[renewables]
forecast = [4, 9]
levels = [1, 0, -1]
transition = [[0.5, 0.25, 0.25], [0.2, 0.6, 0.2], [0.1, 0.3, 0.6]]
[pricing]
alpha = 1
beta = 0.5
gamma1 = 1
gamma2 = 1
[[users]]
theta = [0.7, 1.6]
dmax = 3
[[users]]
theta = [0.9, 1.2, 1.4]
dmin = 1
dmax = 2
)";

TEST(GroupBills, AreEachGroupsUsersExpectedPaymentsAndSumToTheRevenue) {
  const Scenario s = parse_scenario(kTwoGroups, "two groups");
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  const std::vector<GroupBill> bills = group_bills(s.users, sol);
  ASSERT_EQ(bills.size(), 2u);
  EXPECT_EQ(bills[0].group, "users[0]");
  EXPECT_EQ(bills[1].group, "users[1]");
  EXPECT_EQ(bills[0].users, 2);
  EXPECT_EQ(bills[1].users, 3);
  // User by user: Σ_{t,e} Pr·P·d_i, over the users 0..1 and 2..4.
  double by_user[2] = {0, 0};
  for (std::size_t s_ = 0; s_ < sol.outcomes.size(); ++s_)
    for (std::size_t i = 0; i < 5; ++i)
      by_user[i < 2 ? 0 : 1] +=
          sol.outcomes[s_].probability * sol.outcomes[s_].price * sol.demand(static_cast<int>(s_), i);
  EXPECT_NEAR(bills[0].total, by_user[0], 1e-12);
  EXPECT_NEAR(bills[1].total, by_user[1], 1e-12);
  EXPECT_NEAR(bills[1].per_user(), by_user[1] / 3, 1e-12);
  EXPECT_GT(bills[1].total, 0) << "dmin = 1: the second group always buys";
  // The aggregator's revenue is the sum of the bills.
  const DemandResponseIndicators r = demand_response_indicators(sol.outcomes, 2, s.leader, std::nullopt);
  EXPECT_NEAR(bills[0].total + bills[1].total, *r.revenue, 1e-9);
}

TEST(GroupBills, UnderAFlatTariffAreStagesTimesPriceTimesDemand) {
  const Scenario s = parse_scenario(kTwoGroups, "two groups");
  const FlatTariffResponse flat = flat_tariff_response(s, 1.0);
  // θ > 1 buys dmax: user 1 (θ 1.6) 3 units; users 3, 4 (θ 1.2, 1.4) 2 each; user 2 dmin = 1.
  const std::vector<GroupBill> bills = group_bills(s.users, flat, 2);
  ASSERT_EQ(bills.size(), 2u);
  EXPECT_DOUBLE_EQ(bills[0].total, 2 * 1.0 * 3);
  EXPECT_DOUBLE_EQ(bills[1].total, 2 * 1.0 * (1 + 2 + 2));
}

TEST(GroupBills, NeedProfilesAndTreatUsersWithoutGroupsAsOne) {
  const Scenario s = parse_scenario(kTwoGroups, "two groups");
  DemandGameOptions totals;
  totals.profiles = false;
  EXPECT_TRUE(group_bills(s.users, DemandGameSolver(s).solve(s.pricing, totals)).empty());
  Population flat_users = s.users;
  flat_users.group_first.clear();
  flat_users.group_keys.clear();
  const std::vector<GroupBill> one = group_bills(flat_users, DemandGameSolver(s).solve(s.pricing, {}));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].group, "users");
  EXPECT_EQ(one[0].users, 5);
}

}  // namespace
}  // namespace smg
