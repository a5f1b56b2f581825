// The price rule families of [pricing] rule = ... (issue 21): per-stage with equal α_t, β_t is
// the study rule, time-of-use separates (one block is the flat tariff), bad inputs name the key,
// and a rule nonlinear in D fails Monderer–Shapley's 4-cycle test.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_runner.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/demand_game/stage_game.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/model/two_tier_price.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

const std::string kChain = R"(
[renewables]
forecast = [10, 20, 30]
levels = [1, 0]
transition = [[0.5, 0.5], ["1/3", "2/3"]]
[leader]
unit_cost = 1
penalty = 0.1
target = 20
[[users]]
theta = [0.9, 1.0, 1.1, 1.2, 1.3]
dmin = 1
dmax = 4
)";

std::string message_of(const std::string& pricing) {
  try {
    parse_scenario(kChain + pricing, "s.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioPricingRules, PerStageWithEqualAlphaBetaIsTheStudyRule) {
  const Scenario study = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  const Scenario per_stage = load_scenario(testing::source_path("tests/data/tariffs/per_stage_50_users.toml"));
  EXPECT_EQ(per_stage.pricing.family, PriceRuleFamily::PerStage);
  const DemandGameSolution a = DemandGameSolver(study).solve(study.pricing, {});
  const DemandGameSolution b = DemandGameSolver(per_stage).solve(per_stage.pricing, {});
  ASSERT_EQ(a.outcomes.size(), b.outcomes.size());
  for (std::size_t s = 0; s < a.outcomes.size(); ++s) {  // the same bytes, not only close
    EXPECT_EQ(a.outcomes[s].a, b.outcomes[s].a);
    EXPECT_EQ(a.outcomes[s].b, b.outcomes[s].b);
    EXPECT_EQ(a.outcomes[s].total_demand, b.outcomes[s].total_demand);
    EXPECT_EQ(a.outcomes[s].price, b.outcomes[s].price);
  }
  EXPECT_EQ(a.leader_payoff, b.leader_payoff);
  for (std::size_t i = 0; i < study.users.size(); ++i) EXPECT_EQ(a.values[i], b.values[i]);
}

TEST(ScenarioPricingRules, TimeOfUseSeparatesAndEveryUserAnswersAlone) {
  const Scenario s = load_scenario(testing::source_path("tests/data/tariffs/time_of_use_50_users.toml"));
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  EXPECT_EQ(sol.solver, "separable");
  ASSERT_TRUE(sol.ne_gap);
  EXPECT_EQ(*sol.ne_gap, 0.0);
  const std::size_t n = s.users.size();
  for (int k = 0; k < s.chain.stage_games(); ++k) {
    const StageOutcome& o = sol.outcomes[k];
    EXPECT_EQ(o.a, 0.0);
    EXPECT_EQ(o.b, s.pricing.block_price(o.t));
    const StageGame g(s.users, {o.a, o.b});
    for (std::size_t i = 0; i < n; ++i) {
      // Each user's own best response, whatever the others do (D_−i = 0 or anything else).
      EXPECT_EQ(sol.demand(k, i), g.best_response(i, 0.0)) << "stage game " << k << " user " << i;
      EXPECT_EQ(sol.demand(k, i), g.best_response(i, 1e3));
    }
  }
}

TEST(ScenarioPricingRules, TimeOfUseWithOneBlockIsTheFlatTariff) {
  const Scenario s = parse_scenario(kChain + "[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 3, 1.05]]\n", "s.toml");
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  const FlatTariffResponse flat = flat_tariff_response(s, 1.05);
  for (int k = 0; k < s.chain.stage_games(); ++k) {
    EXPECT_EQ(sol.outcomes[k].price, flat.outcomes[k].price);
    EXPECT_EQ(sol.outcomes[k].total_demand, flat.outcomes[k].total_demand);
    for (std::size_t i = 0; i < s.users.size(); ++i) EXPECT_EQ(sol.demand(k, i), flat.demands[i]);
  }
}

TEST(ScenarioPricingRules, AffineTableGivesItsCoefficients) {
  const Scenario s = parse_scenario(kChain +
                                        "[pricing]\nrule = \"affine-table\"\na = [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]]\n"
                                        "b = [[1, 1.1], [1.2, 1.3], [1.4, 1.5]]\n",
                                    "s.toml");
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  EXPECT_EQ(sol.outcomes[3].a, 0.4);
  EXPECT_EQ(sol.outcomes[3].b, 1.3);
  EXPECT_EQ(*sol.ne_gap, 0.0);
}

TEST(ScenarioPricingRules, BadInputsNameTheKeyAndLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"[pricing]\nrule = \"per-stage\"\nalpha = [1, 2]\nbeta = [1, 1, 1]\ngamma1 = 1\ngamma2 = 1\n",
       "s.toml:17: pricing.beta: has 3 values, must have as many as pricing.alpha (2)"},
      {"[pricing]\nrule = \"per-stage\"\nalpha = [1, 2]\nbeta = [1, 1]\ngamma1 = 1\ngamma2 = 1\n",
       "s.toml:16: pricing.alpha: has 2 values, must have one α_t per stage (3 stages)"},
      {"[pricing]\nrule = \"affine-table\"\na = [[0.1, 0.2], [0.3], [0.5, 0.6]]\nb = [[1, 1], [1, 1], [1, 1]]\n",
       "pricing.b[1]: has 2 values, must have as many as pricing.a[1] (1)"},
      {"[pricing]\nrule = \"affine-table\"\na = [[0.1], [0.3], [0.5]]\nb = [[1], [1], [1]]\n",
       "pricing.a[0]: has 1 values, must have one per renewable level (3 stages × 2 levels)"},
      {"[pricing]\nrule = \"affine-table\"\na = [[0.1, 0.2], [-0.3, 0.4], [0.5, 0.6]]\nb = [[1, 1], [1, 1], [1, 1]]\n",
       "pricing.a[1][0]: value -0.3 is not allowed, must be a finite slope > 0"},
      {"[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 1, 1.0], [3, 2, 1.1]]\n",
       "pricing.blocks[1]: first stage 3 is after last stage 2"},
      {"[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 1, 1.0], [3, 3, 1.1]]\n",
       "pricing.blocks[1]: starts at stage 3, must start at stage 2"},
      {"[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 2, 1.0]]\n",
       "pricing.blocks[0]: ends at stage 2, the last block must end at the last stage (3)"},
      {"[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 3, -1.0]]\n", "pricing.blocks[0]: value -1 is not allowed"},
      {"[pricing]\nrule = \"hourly\"\n",
       "pricing.rule: \"hourly\" is not known, must be study, per-stage, "
       "time-of-use or affine-table"},
      {"[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 3, 1.0]]\nalpha = 1\n", "pricing"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string m = message_of(text);
    EXPECT_NE(m.find(expected), std::string::npos) << text << "\n gave: " << m;
  }
}

TEST(ScenarioPricingRules, CliRefusesABadTableWithExitOneAndWritesNothing) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "smg_pricing_rules_cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  testing::write_text(dir / "bad.toml",
                      kChain + "[pricing]\nrule = \"affine-table\"\na = [[0.1, 0.2]]\nb = [[1, 1]]\n");
  const testing::CliResult r =
      testing::run_smg("solve '" + (dir / "bad.toml").string() + "' --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("pricing.a: has 1 rows, must have one row per stage (3 stages × 2 levels)"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  // smg price searches the study rule only.
  testing::write_text(dir / "tou.toml", kChain + "[pricing]\nrule = \"time-of-use\"\nblocks = [[1, 3, 1.0]]\n");
  const testing::CliResult p = testing::run_smg("price '" + (dir / "tou.toml").string() + "'");
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_NE(p.err.find("pricing.rule: is \"time-of-use\""), std::string::npos) << p.err;
  std::filesystem::remove_all(dir);
}

// docs/model.md "Price rules and the potential": the 4-cycle (1,0) → (2,0) → (2,1) → (1,1) → (1,0).
TEST(PriceRuleFamilies, FourCycleSumsToZeroForAffineAndNotForTwoTierPrices) {
  const double theta[] = {1.5, 1.2};
  const TwoTierPrice two_tier{0.1, 1.0, 2.0, 0.3};
  auto nonlinear = [&](int i, std::int64_t d1, std::int64_t d2) {
    return two_tier.payoff(theta[i], i == 0 ? d1 : d2, static_cast<double>(d1 + d2));
  };
  EXPECT_NEAR(four_cycle_sum(nonlinear, 1, 0, 2, 1), 0.2, 1e-12);  // (x1 − x2)·Δ²P(1) = 1.1 − 2.4 + 1.5

  Population users;  // the same two users, D_i = {0..2}, under the affine P = 0.1·D + 1
  users.theta = {theta[0], theta[1]};
  users.dmin = {0, 0};
  users.dmax = {2, 2};
  const StageGame affine(users, {0.1, 1.0});
  auto linear = [&](int i, std::int64_t d1, std::int64_t d2) {
    return affine.payoff(static_cast<std::size_t>(i), i == 0 ? d1 : d2, static_cast<double>(d1 + d2));
  };
  for (std::int64_t x1 = 0; x1 <= 2; ++x1)
    for (std::int64_t x2 = 0; x2 <= 2; ++x2)
      for (std::int64_t y1 = 0; y1 <= 2; ++y1)
        for (std::int64_t y2 = 0; y2 <= 2; ++y2) EXPECT_NEAR(four_cycle_sum(linear, x1, x2, y1, y2), 0.0, 1e-12);
}

}  // namespace
}  // namespace smg
