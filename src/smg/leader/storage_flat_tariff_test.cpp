#include "smg/leader/storage_flat_tariff.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/bills.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

// One user, 2 stages, 2 renewable levels (both reachable at stage 1), a battery of one unit
// and a concave utility table; the user's physics below the chain.
std::string one_user(const std::string& physics) {
  return R"(
[renewables]
forecast = [4, 2]
levels = [1, -1]
initial = [0.4, 0.6]
transition = [[0.7, 0.3], [0.2, 0.8]]
[pricing]
alpha = 1
beta = 1
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 1
penalty = 0.1
target = 1
[[users]]
utility = [0, 1.13, 1.91]
dmax = 2
bmax = 1
cmax = 2
)" + physics;
}

struct Best {
  double value = -std::numeric_limits<double>::infinity();
  std::vector<double> bills;  // of every policy within 1e-9 of the best value
};

// Every deterministic Markov policy of the one user: an action at every state that can be
// reached (t = 0 at b¹, every (l, b) after), each valued by the reference enumeration of
// testing::brute_force_values (the battery step and payoffs written out from the docs).
Best brute_force(const Scenario& flat) {
  const StorageGame game(flat);
  EXPECT_EQ(game.classes(), 1u);
  std::vector<std::size_t> states;  // state indices the enumeration varies
  std::vector<int> counts;
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 0; l < game.levels(); ++l)
      for (int b = 0; b < game.storage_levels(0); ++b) {
        if (t == 0 && b != game.initial_storage(0)) continue;
        states.push_back(game.state_index(0, t, l, b));
        counts.push_back(game.action_count(0, t, l, b));
      }
  PurePolicy pure;
  pure.action.assign(game.states(), 0);
  std::vector<std::pair<double, double>> all;  // (value, bill)
  std::function<void(std::size_t)> walk = [&](std::size_t k) {
    if (k == states.size()) {
      const testing::BruteForceValues v = testing::brute_force_values(flat, game, Policy::from_pure(game, pure));
      all.emplace_back(v.values[0], v.bills[0]);
      return;
    }
    for (int a = 0; a < counts[k]; ++a) {
      pure.action[states[k]] = a;
      walk(k + 1);
    }
  };
  walk(0);
  Best best;
  for (const auto& [value, bill] : all) best.value = std::max(best.value, value);
  for (const auto& [value, bill] : all)
    if (value >= best.value - 1e-9) best.bills.push_back(bill);
  return best;
}

// The flat response is the best of every deterministic Markov policy (ideal and lossy
// batteries with own generation, stored energy at the start or not), its value the MDP's and
// the lattice's, its bill the optimum's (the optima's bills agree at these prices).
TEST(StorageFlatTariff, EqualsABruteForceOverEveryDeterministicMarkovPolicy) {
  const std::string physics[] = {
      "initial_storage = 1\n",
      "charge_efficiency = 0.9\ndischarge_efficiency = 0.85\nstanding_loss = 0.1\nthroughput_cost = 0.03\n"
      "holding_cost = 0.01\ngeneration_share = 0.3\n",
  };
  for (const std::string& p : physics)
    for (const double price : {0.35, 0.62, 0.9, 1.27}) {
      SCOPED_TRACE(::testing::Message() << p << "price " << price);
      const Scenario s = parse_scenario(one_user(p), "one");
      const StorageFlatTariff r = storage_flat_tariff_response(s, price);
      Scenario flat = s;
      flat.pricing = flat_tariff_rule(2, price);
      const Best best = brute_force(flat);
      ASSERT_FALSE(best.bills.empty());
      for (double bill : best.bills) ASSERT_NEAR(bill, best.bills[0], 1e-9) << "the optima's bills differ: a tie";
      ASSERT_EQ(r.values.size(), 1u);
      EXPECT_NEAR(r.values[0], best.value, 1e-9);
      ASSERT_EQ(r.evaluation.values.size(), 1u);
      EXPECT_NEAR(r.evaluation.values[0], best.value, 1e-9);
      EXPECT_NEAR(r.evaluation.bills[0], best.bills[0], 1e-9);
      EXPECT_EQ(r.class_of, std::vector<std::uint32_t>{0});
      for (const StageExpectation& st : r.evaluation.stages) EXPECT_EQ(st.price, price);
    }
}

// Linear users, with and without an (ideal, initially empty) battery: the closed form of
// flat_tariff.hpp, d = dmax above θ and dmin at and below it (the tie at θ = p̄ included).
const char* kLinearUsers = R"(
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
count = 2
theta = 1.5
dmax = 4
[[users]]
theta = 1.2
dmax = 3
bmax = 2
)";

TEST(StorageFlatTariff, EqualsTheClosedFormOnLinearUsers) {
  const Scenario s = parse_scenario(kLinearUsers, "linear");
  for (const double price : {0.5, 0.8, 1.0, 1.1, 1.2, 1.5, 2.0}) {
    SCOPED_TRACE(::testing::Message() << "price " << price);
    const FlatTariffResponse closed = flat_tariff_response(s, price);
    const StorageFlatTariff r = storage_flat_tariff_response(s, price);
    ASSERT_EQ(r.class_of.size(), s.users.size());
    double total = 0;
    for (std::size_t i = 0; i < s.users.size(); ++i) {
      const std::uint32_t c = r.class_of[i];
      EXPECT_NEAR(r.evaluation.bills[c], 2 * price * closed.demands[i], 1e-12) << "user " << i;
      EXPECT_NEAR(r.evaluation.values[c], closed.values[i], 1e-12) << "user " << i;
      EXPECT_NEAR(r.values[c], closed.values[i], 1e-12) << "user " << i;
      total += closed.demands[i];
    }
    for (const StageExpectation& st : r.evaluation.stages)
      if (st.probability > 0) EXPECT_NEAR(st.total_demand, total, 1e-12);
    // The group bills of both agree.
    const std::vector<GroupBill> a = group_bills(s.users, closed, 2);
    const std::vector<GroupBill> b = group_bills(s.users, r.class_of, r.evaluation.bills);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k].total, b[k].total, 1e-12) << a[k].group;
  }
}

// Where the closed form misses: a linear user who starts with a unit stored and can consume at
// most what it may buy (cmax = dmax = 2) uses the stored unit and buys one unit less over the
// two stages (3 at 1.1, not 4); its value is 2·(1.5·2) − 3·1.1.
TEST(StorageFlatTariff, AUserWithStoredEnergyAndNoRoomToConsumeItBuysLess) {
  std::string text = kLinearUsers;
  text = text.substr(0, text.find("[[users]]")) + "[[users]]\ntheta = 1.5\ndmax = 2\nbmax = 1\ncmax = 2\ninitial_storage = 1\n";
  const Scenario s = parse_scenario(text, "stored");
  const StorageFlatTariff r = storage_flat_tariff_response(s, 1.1);
  EXPECT_NEAR(r.evaluation.bills[0], 3 * 1.1, 1e-12);
  EXPECT_NEAR(r.values[0], 2 * 1.5 * 2 - 3 * 1.1, 1e-12);
  EXPECT_NEAR(flat_tariff_response(s, 1.1).demands[0] * 2 * 1.1, 4 * 1.1, 1e-12) << "the closed form's 4 units";
}

TEST(StorageFlatTariff, RefusesAPriceThatIsNotPositive) {
  const Scenario s = parse_scenario(kLinearUsers, "linear");
  for (const double bad : {0.0, -1.0, std::nan("")}) {
    try {
      (void)storage_flat_tariff_response(s, bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("baseline.flat_price"), std::string::npos) << e.what();
    }
  }
}

// Σ Pr·P·D / Σ Pr·D of an evaluation: its revenue over its expected energy.
TEST(StorageFlatTariff, RevenueNeutralPriceIsRevenueOverEnergy) {
  ProfileEvaluation e;
  e.stages = {{0, 0, 1, 0.25, 4, 2}, {0, 1, 2, 0.75, 2, 3}, {1, 0, 1, 0, 9, 9}};
  e.sales.revenue = 7;
  EXPECT_DOUBLE_EQ(revenue_neutral_flat_price(e), 7 / (0.25 * 4 + 0.75 * 2));
  e.stages = {{0, 0, 1, 1, 0, 2}};
  EXPECT_THROW((void)revenue_neutral_flat_price(e), Error);
}

}  // namespace
}  // namespace smg
