#include "smg/leader/flat_tariff.hpp"

#include <gtest/gtest.h>

#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

// Three users: θ = 0.8 (D = {0..2}), θ = 1 (D = {1..3}), θ = 1.5 (D = {0..4}); two stages,
// stage 2 at e = 7 or 3 with probabilities 1/2.
const char* kThreeUsers = R"(
[renewables]
forecast = [4, 5]
levels = [2, -2]
transition = [[0.5, 0.5], [0.5, 0.5]]
initial = [0, 1]
[pricing]
alpha = 1
beta = 1
gamma1 = 1
gamma2 = 1
[[users]]
theta = 0.8
dmax = 2
[[users]]
theta = 1
dmin = 1
dmax = 3
[[users]]
theta = 1.5
dmax = 4
)";

TEST(FlatTariff, EachUserBuysItsMostAboveThePriceAndItsLeastOtherwise) {
  const Scenario s = parse_scenario(kThreeUsers, "three");
  const FlatTariffResponse r = flat_tariff_response(s, 1.0);
  // θ = 0.8 < 1: dmin 0; θ = 1 = p̄: indifferent, dmin 1; θ = 1.5 > 1: dmax 4.
  EXPECT_EQ(r.demands, (std::vector<std::int32_t>{0, 1, 4}));
  // V_i = T·(θ_i − p̄)·d_i with T = 2.
  ASSERT_EQ(r.values.size(), 3u);
  EXPECT_DOUBLE_EQ(r.values[0], 0);
  EXPECT_DOUBLE_EQ(r.values[1], 0);
  EXPECT_DOUBLE_EQ(r.values[2], 2 * 0.5 * 4);
  ASSERT_EQ(r.outcomes.size(), 4u);
  const double e[] = {6, 2, 7, 3}, pr[] = {0, 1, 0.5, 0.5};
  for (int s_index = 0; s_index < 4; ++s_index) {
    const StageOutcome& o = r.outcomes[static_cast<std::size_t>(s_index)];
    EXPECT_EQ(o.t, s_index / 2);
    EXPECT_EQ(o.level, s_index % 2);
    EXPECT_DOUBLE_EQ(o.e, e[s_index]);
    EXPECT_DOUBLE_EQ(o.probability, pr[s_index]);
    EXPECT_DOUBLE_EQ(o.total_demand, 5);
    EXPECT_DOUBLE_EQ(o.price, 1);
    EXPECT_DOUBLE_EQ(o.a, 0);
    EXPECT_DOUBLE_EQ(o.controllable, 5 - e[s_index]);
  }
  EXPECT_THROW(flat_tariff_response(s, 0), Error);
  EXPECT_THROW(flat_tariff_response(s, std::nan("")), Error);
}

TEST(FlatTariff, DemandCurveIsTheSumOfTheUsersSteps) {
  const Scenario s = parse_scenario(kThreeUsers, "three");
  const std::vector<double> prices = {0.1, 0.8, 0.9, 1.0, 1.2, 1.5, 2};
  // Below 0.8 everybody buys dmax (2 + 3 + 4); at 0.8 the first user drops to 0; at 1 the
  // second drops to 1; at 1.5 the third drops to 0.
  EXPECT_EQ(flat_tariff_demand_curve(s.users, prices), (std::vector<double>{9, 7, 7, 5, 5, 1, 1}));
  // It agrees with the response at every price.
  for (double p : prices) {
    double total = 0;
    for (std::int32_t d : flat_tariff_response(s, p).demands) total += d;
    EXPECT_EQ(flat_tariff_demand_curve(s.users, {p}).front(), total) << p;
  }
}

TEST(FlatTariff, RevenueNeutralPriceIsTheDemandWeightedMeanPrice) {
  std::vector<StageOutcome> outcomes(3);
  outcomes[0].probability = 0.5, outcomes[0].total_demand = 4, outcomes[0].price = 2;
  outcomes[1].probability = 0.5, outcomes[1].total_demand = 0, outcomes[1].price = 9;
  outcomes[2].probability = 1, outcomes[2].total_demand = 2, outcomes[2].price = 1;
  // Revenue 0.5·8 + 0 + 2 = 6 over energy 2 + 2 = 4.
  EXPECT_DOUBLE_EQ(revenue_neutral_flat_price(outcomes), 1.5);
  outcomes[0].total_demand = outcomes[2].total_demand = 0;
  EXPECT_THROW(revenue_neutral_flat_price(outcomes), Error);
}

TEST(FlatTariff, NeedsLinearUtility) {
  const Scenario s = parse_scenario(R"(
[renewables]
forecast = [4]
levels = [0]
transition = [[1]]
[pricing]
alpha = 1
beta = 1
gamma1 = 1
gamma2 = 1
[[users]]
utility = [0, 1, 1.5]
dmax = 2
)",
                                    "table");
  EXPECT_THROW(flat_tariff_response(s, 1), Error);
  EXPECT_THROW(flat_tariff_demand_curve(s.users, {1}), Error);
}

}  // namespace
}  // namespace smg
