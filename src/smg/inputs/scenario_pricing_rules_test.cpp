// The price rule families of [pricing] rule = ... (issue 21): per-stage with equal α_t, β_t is
// the study rule, time-of-use separates (one block is the flat tariff), bad inputs name the key,
// and a rule nonlinear in D fails Monderer–Shapley's 4-cycle test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>
#include <tuple>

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
       "time-of-use, affine-table or two-tier"},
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

// rule = "two-tier" (docs/scenario-format.md): the study rule's α, β, γ1, γ2 with threshold D* and alpha_high.
const std::string kTwoTier =
    "[pricing]\nrule = \"two-tier\"\nalpha = 2\nbeta = 1\ngamma1 = 1\ngamma2 = 1\nthreshold = 8\nalpha_high = 9\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(ScenarioPricingRules, TwoTierGivesTheNonlinearPriceAndItsExactNeGap) {
  const Scenario s = parse_scenario(kChain + kTwoTier + "[solver]\nmethod = \"fip\"\n", "s.toml");
  EXPECT_EQ(s.pricing.family, PriceRuleFamily::TwoTier);
  EXPECT_FALSE(s.pricing.affine());
  DemandGameOptions options;
  options.solver = DemandSolverKind::Fip;
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, options);
  EXPECT_EQ(sol.solver, "best-response dynamics (general game)");
  ASSERT_TRUE(sol.fip);
  EXPECT_TRUE(sol.fip->converged);
  const std::size_t n = s.users.size();
  double largest = 0;
  for (int k = 0; k < s.chain.stage_games(); ++k) {
    const StageOutcome& o = sol.outcomes[k];
    // The price from the definition: a = α/(n·e + γ1), a_high = α_high/(n·e + γ1), b = β/(e + γ2).
    const double a = 2 / (static_cast<double>(n) * o.e + 1), a_high = 9 / (static_cast<double>(n) * o.e + 1);
    const double b = 1 / (o.e + 1);
    auto P = [&](double D) { return D <= 8 ? b + a * D : b + a * 8 + a_high * (D - 8); };
    EXPECT_NEAR(o.price, P(o.total_demand), 1e-12);
    double gap = 0;  // every user's best unilateral change, by a scan of D_i
    for (std::size_t i = 0; i < n; ++i) {
      const double d = sol.demand(k, i), others = o.total_demand - d;
      for (std::int32_t x = s.users.dmin[i]; x <= s.users.dmax[i]; ++x)
        gap = std::max(gap, (s.users.theta[i] - P(others + x)) * x - (s.users.theta[i] - P(o.total_demand)) * d);
    }
    ASSERT_TRUE(o.ne_gap);
    EXPECT_NEAR(*o.ne_gap, gap, 1e-12) << "stage game " << k;
    EXPECT_FALSE(o.potential) << "a general game has no potential";
    largest = std::max(largest, gap);
  }
  EXPECT_NEAR(*sol.ne_gap, largest, 1e-12);
  EXPECT_EQ(*sol.ne_gap, 0.0);
  // The potential maximiser refuses it, with the reason and what works.
  try {
    DemandGameSolver(s).solve(s.pricing, {});
    ADD_FAILURE() << "the potential maximiser accepted a two-tier rule";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("solver: is \"potential\""), std::string::npos) << m;
    EXPECT_NE(m.find("not exact potential games"), std::string::npos) << m;
    EXPECT_NE(m.find("docs/model.md 3.3a"), std::string::npos) << m;
    EXPECT_NE(m.find("solver = \"fip\""), std::string::npos) << m;
  }
}

TEST(ScenarioPricingRules, TwoTierBadInputsNameTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {replaced(kTwoTier, "threshold = 8", "threshold = -1"), "pricing.threshold: value -1 is not allowed"},
      {replaced(kTwoTier, "alpha_high = 9", "alpha_high = 0"), "pricing.alpha_high: value 0 is not allowed"},
      {replaced(kTwoTier, "alpha_high = 9", "alpha_high = -2"), "pricing.alpha_high: value -2 is not allowed"},
      {replaced(kTwoTier, "alpha_high = 9\n", ""), "pricing.alpha_high"},
      {replaced(kTwoTier, "threshold = 8\n", ""), "pricing.threshold"},
      {replaced(kTwoTier, "alpha = 2\n", "alpha = 0\n"), "pricing.alpha: value 0 is not allowed"},
      {kTwoTier + "slope = 3\n", "slope"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string m = message_of(text);
    EXPECT_NE(m.find(expected), std::string::npos) << text << "\n gave: " << m;
  }
  EXPECT_NE(message_of(replaced(kTwoTier, "alpha_high = 9\n", "")).find("is missing"), std::string::npos)
      << message_of(replaced(kTwoTier, "alpha_high = 9\n", ""));
}

std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ScenarioPricingRules, CliTwoTierWithAlphaHighEqualToAlphaWritesTheStudyRulesFiles) {
  const std::filesystem::path dir = fresh_dir("smg_two_tier_affine");
  // Example 2 without its pricing grid (a grid searches the study rule only), once as the study
  // rule and once as rule = "two-tier" with alpha_high = alpha (and a threshold inside the totals).
  std::string study = testing::read_text(testing::source_path("scenarios/example2_50_users.toml"));
  study = replaced(study, "[pricing.grid]   # Example 4\nalpha = [19, 20, 21]\nbeta = [19, 20, 21]\n", "");
  const std::string two_tier =
      replaced(study, "[pricing]\nalpha = 19\n",
               "[pricing]\nrule = \"two-tier\"\nthreshold = 100\nalpha_high = 19\nalpha = 19\n");
  testing::write_text(dir / "study.toml", study);
  testing::write_text(dir / "two_tier.toml", two_tier);
  for (const std::string solver : {"potential", "fip"}) {
    const std::filesystem::path a = dir / ("study_" + solver), b = dir / ("two_tier_" + solver);
    for (const auto& [file, out] : {std::pair{dir / "study.toml", a}, std::pair{dir / "two_tier.toml", b}}) {
      const testing::CliResult r =
          testing::run_smg("solve '" + file.string() + "' --solver " + solver + " --out '" + out.string() + "'");
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(a)) {
      const std::string name = entry.path().filename().string();
      ASSERT_TRUE(std::filesystem::exists(b / name)) << name;
      ++files;
      if (name == "summary.json") {
        // The same document but for the rule's own description and the run's metadata.
        nlohmann::json x = nlohmann::json::parse(bytes_of(a / name)), y = nlohmann::json::parse(bytes_of(b / name));
        EXPECT_EQ(y["pricing"]["rule"], "two-tier");
        EXPECT_EQ(y["pricing"]["alpha_high"], x["pricing"]["alpha"]);
        for (nlohmann::json* j : {&x, &y}) j->erase("pricing"), j->erase("metadata");
        EXPECT_EQ(x.dump(), y.dump()) << solver;
      } else if (name == ".smg-output") {
        // The folder's manifest lists the files with their sizes: all equal but summary.json's.
        std::string x = bytes_of(a / name), y = bytes_of(b / name);
        for (std::string* m : {&x, &y}) {
          const std::size_t at = m->find("\tsummary.json");
          const std::size_t from = m->rfind('\t', at - 1);
          m->erase(from, at - from);
        }
        EXPECT_EQ(x, y) << solver;
      } else {
        EXPECT_EQ(bytes_of(a / name), bytes_of(b / name)) << solver << ": " << name;
      }
    }
    EXPECT_GE(files, solver == "fip" ? 8u : 7u) << solver;
  }
  std::filesystem::remove_all(dir);
}

TEST(ScenarioPricingRules, CliPriceSearchesTwoTierByBestResponseDynamicsWithEachPointsNeGap) {
  const std::string sample = testing::source_path("tests/data/tariffs/two_tier_50_users.toml");
  const testing::CliResult r = testing::run_smg("price '" + sample + "' --alpha 18,19,20 --beta 19,21 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["solver"], "best-response dynamics (general game)");
  ASSERT_EQ(j["grid"].size(), 6u);
  for (const nlohmann::json& point : j["grid"]) {
    ASSERT_TRUE(point["ne_gap"].is_number()) << point.dump();
    EXPECT_GE(point["ne_gap"].get<double>(), 0.0);
  }
  // Each point is the solve of the scenario at that (α, β), threshold and alpha_high kept.
  const Scenario s = load_scenario(sample);
  DemandGameOptions options;
  options.solver = DemandSolverKind::Fip;
  for (const nlohmann::json& point : j["grid"]) {
    PricingRule rule = s.pricing;
    rule.alpha = point["alpha"].get<double>();
    rule.beta = point["beta"].get<double>();
    const DemandGameSolution sol = DemandGameSolver(s).solve(rule, options);
    EXPECT_EQ(point["ne_gap"].get<double>(), *sol.ne_gap);
    double u = 0;
    for (const StageOutcome& o : sol.outcomes) {
      const double c = o.total_demand - o.e - s.leader->target;
      u += o.probability *
           (o.price * o.total_demand - s.leader->unit_cost * (o.total_demand - o.e) - 0.5 * s.leader->penalty * c * c);
    }
    EXPECT_NEAR(point["leader_payoff"].get<double>(), u, 1e-9 * std::max(1.0, std::abs(u)));
  }
}

TEST(ScenarioPricingRules, CliReportSolvesTwoTierByBestResponseDynamics) {
  const std::filesystem::path dir = fresh_dir("smg_two_tier_report");
  const std::string sample = testing::source_path("tests/data/tariffs/two_tier_50_users.toml");
  const testing::CliResult r = testing::run_smg("report '" + sample + "' --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(bytes_of(dir / "out" / "solve" / "summary.json"));
  EXPECT_EQ(j["solver"], "best-response dynamics (general game)");
  EXPECT_EQ(j["pricing"]["rule"], "two-tier");
  EXPECT_TRUE(j["ne_gap"].is_number());
  std::filesystem::remove_all(dir);
}

TEST(ScenarioPricingRules, CliRefusesThePotentialMaximiserAndTheStorageGameForTwoTier) {
  const std::filesystem::path dir = fresh_dir("smg_two_tier_refusals");
  const std::string sample = testing::source_path("tests/data/tariffs/two_tier_50_users.toml");
  const testing::CliResult potential =
      testing::run_smg("solve '" + sample + "' --solver potential --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(potential.exit_code, 2);  // the flag chose it: a usage error naming the flag
  EXPECT_NE(potential.err.find("smg: error: --solver: is \"potential\""), std::string::npos) << potential.err;
  EXPECT_NE(potential.err.find("docs/model.md 3.3a"), std::string::npos) << potential.err;
  EXPECT_NE(potential.err.find("solver = \"fip\""), std::string::npos) << potential.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  // G1: smg learn, and smg solve on a storage scenario (the lift's certificate is G1's).
  const testing::CliResult learn = testing::run_smg("learn '" + sample + "' --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(learn.exit_code, 1);
  EXPECT_NE(learn.err.find("two_tier_50_users.toml: pricing.rule: is \"two-tier\""), std::string::npos) << learn.err;
  EXPECT_NE(learn.err.find("the storage game G1"), std::string::npos) << learn.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::string storage = testing::read_text(testing::source_path("scenarios/example3_3_users.toml"));
  storage = replaced(storage, "[pricing]\n", "[pricing]\nrule = \"two-tier\"\nthreshold = 5\nalpha_high = 3\n");
  testing::write_text(dir / "storage.toml", storage);
  const testing::CliResult solve = testing::run_smg("solve '" + (dir / "storage.toml").string() +
                                                    "' --solver fip --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(solve.exit_code, 1);
  EXPECT_NE(solve.err.find("storage.toml: pricing.rule: is \"two-tier\""), std::string::npos) << solve.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  // smg price: the potential maximiser refused before any grid point.
  const testing::CliResult price = testing::run_smg("price '" + sample +
                                                    "' --alpha 18,19 --beta 20,21 --solver "
                                                    "potential --out '" +
                                                    (dir / "out").string() + "'");
  EXPECT_EQ(price.exit_code, 2);
  EXPECT_NE(price.err.find("smg: error: --solver: is \"potential\""), std::string::npos) << price.err;
  // The scenario's own [solver] method = "potential": the key and exit 1.
  testing::write_text(dir / "potential.toml",
                      replaced(testing::read_text(sample), "method = \"fip\"", "method = \"potential\""));
  const testing::CliResult file_chose =
      testing::run_smg("solve '" + (dir / "potential.toml").string() + "' --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(file_chose.exit_code, 1);
  EXPECT_NE(file_chose.err.find("potential.toml: solver.method: is \"potential\""), std::string::npos)
      << file_chose.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  // Bad inputs: exit 1, the key named, nothing written.
  for (const auto& [from, to, key] : {std::tuple{"threshold = 100", "threshold = -1", "pricing.threshold"},
                                      std::tuple{"alpha_high = 57", "alpha_high = 0", "pricing.alpha_high"},
                                      std::tuple{"alpha_high = 57", "", "pricing.alpha_high"},
                                      std::tuple{"alpha_high = 57", "alpha_high = 57\nslope = 2", "slope"}}) {
    testing::write_text(dir / "bad.toml", replaced(testing::read_text(sample), from, to));
    const testing::CliResult r =
        testing::run_smg("solve '" + (dir / "bad.toml").string() + "' --out '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 1) << key;
    EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << key;
  }
  std::filesystem::remove_all(dir);
}


// PricingRule::as_per_stage keeps every stage game's slope and intercept bit for bit.
TEST(ScenarioPricingRules, TheStudyRulesPerStageFormHasTheSamePrices) {
  PricingRule study{19.5, 20.25, 3, 0.7};
  const PricingRule hourly = study.as_per_stage(4);
  EXPECT_EQ(hourly.family, PriceRuleFamily::PerStage);
  for (int t = 0; t < 4; ++t)
    for (double e : {0.0, 1.5, 37.0}) {
      EXPECT_EQ(hourly.coefficients(t, 0, e, 50).a, study.coefficients(t, 0, e, 50).a);
      EXPECT_EQ(hourly.coefficients(t, 0, e, 50).b, study.coefficients(t, 0, e, 50).b);
    }
  EXPECT_NO_THROW(hourly.validate_shape(4, 1));
}

}  // namespace
}  // namespace smg
