#include "smg/storage_game/no_regret.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/cce_gap.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/storage_game/storage_solver.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

double gap_at(const StorageLearning& r, std::int64_t k) {
  for (const CceGapPoint& p : r.cce_gap)
    if (p.iteration == k) return p.mean_per_user;
  ADD_FAILURE() << "no checkpoint at iteration " << k;
  return 0;
}

NoRegretOptions log_spaced(std::int64_t iterations, CceAveraging averaging = CceAveraging::Uniform) {
  NoRegretOptions o;
  o.iterations = iterations;
  o.averaging = averaging;
  o.checkpoint_every = 0;
  return o;
}

// Example 5: the play converges to the pure equilibrium (store at stage 1 with (3, 2), release
// with (1, 2)), the mixture's CCE gap falls toward 0 and the average policy gets each user the
// equilibrium's value, computed by hand from docs/model.md 6. The mixture keeps the weight 1/(k+1)
// on each early profile, so its gap falls like 1/k (about 3.3/k here): 5000 iterations.
TEST(NoRegret, ReachesExample5sPureEquilibrium) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example5_2_users.toml")));
  const StorageLearning r = no_regret_learning(game, log_spaced(5000));
  EXPECT_EQ(r.algorithm, StorageAlgorithm::NoRegret);
  EXPECT_EQ(r.certificate, "CCE gap");
  EXPECT_TRUE(r.nashconv.empty());
  ASSERT_EQ(r.cce_gap.size(), r.checkpoints.size());
  EXPECT_TRUE(r.cce_gap.back().certificate);
  EXPECT_EQ(r.cce_gap.back().method, "history tree (exact)");
  EXPECT_GT(gap_at(r, 0), 0.01);
  EXPECT_LT(gap_at(r, 5000), 1e-3);
  EXPECT_LT(gap_at(r, 1000), gap_at(r, 100) / 5);
  const int store = find_action(game, 0, 0, 1, 0, 3, 2);
  EXPECT_GT(r.policy.probability[game.probability_index(0, 0, 1, 0) + static_cast<std::size_t>(store)], 0.99);
  for (int l = 0; l < 3; ++l) {
    const int release = find_action(game, 0, 1, l, 1, 1, 2);
    EXPECT_GT(r.policy.probability[game.probability_index(0, 1, l, 1) + static_cast<std::size_t>(release)], 0.99);
  }
  const double e2[] = {3, 2, 1}, p2[] = {0.3, 0.4, 0.3};
  double v = 1.8 - (6.0 / 21 + 1.5 / 11) * 3;
  for (int l = 0; l < 3; ++l) v += p2[l] * (1.8 - (2 / (2 * e2[l] + 1) + 1.5 / (e2[l] + 1)));
  const ProfileEvaluation e = evaluate_path_tree(game, r.policy, false).evaluation;
  EXPECT_NEAR(e.values[0], v, 1e-2);
}

// Linear weights with regret matching+ forget the start like 1/k²: on both examples the gap at
// k is far below uniform averaging's, and 1e-3 is reached within a few hundred iterations.
TEST(NoRegret, LinearAveragingForgetsTheStartFaster) {
  for (const char* file : {"scenarios/example5_2_users.toml", "scenarios/example3_3_users.toml"}) {
    SCOPED_TRACE(file);
    const StorageGame game(load_scenario(testing::source_path(file)));
    EXPECT_EQ(NoRegretOptions{}.averaging, CceAveraging::Linear);
    const StorageLearning linear = no_regret_learning(game, log_spaced(500, CceAveraging::Linear));
    const StorageLearning uniform = no_regret_learning(game, log_spaced(500, CceAveraging::Uniform));
    EXPECT_NEAR(gap_at(linear, 0), gap_at(uniform, 0), 1e-12);  // π⁰ alone in both
    EXPECT_LT(gap_at(linear, 500), 1e-3);
    EXPECT_LT(gap_at(linear, 500), gap_at(uniform, 500) / 10);
    for (std::int64_t k : {10, 100, 500}) EXPECT_LT(gap_at(linear, k), gap_at(linear, k / 10 > 0 ? k / 10 : 1)) << k;
  }
}

TEST(NoRegret, CceGapWithinOneThousandthOnExample3) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  const StorageLearning r = no_regret_learning(game, log_spaced(5000));
  EXPECT_TRUE(r.cce_gap.back().certificate);
  EXPECT_LE(r.cce_gap.back().mean_per_user, 1e-3);
  EXPECT_LE(r.cce_gap.back().max_per_user, 1e-3 * static_cast<double>(game.users()));
  EXPECT_GE(r.cce_gap.back().max_per_user, r.cce_gap.back().mean_per_user);
  for (std::int64_t k : {10, 100, 1000, 5000}) EXPECT_LT(gap_at(r, k), gap_at(r, k / 10)) << k;
}

// Iteration 0's mixture is the uniform start alone: its CCE gap is the start's NashConv.
TEST(NoRegret, TheStartsGapIsItsNashConvAndTheToleranceStops) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  NoRegretOptions o = log_spaced(1000);
  o.checkpoint_every = 1;
  o.cce_gap_tolerance = 1e-2;
  const StorageLearning a = no_regret_learning(game, o), b = no_regret_learning(game, o);
  EXPECT_NEAR(a.cce_gap.front().mean_per_user, nash_conv(game, Policy::uniform(game)).mean_per_user, 1e-12);
  EXPECT_TRUE(a.converged);
  EXPECT_LT(a.iterations, 1000);
  EXPECT_LE(a.cce_gap.back().mean_per_user, 1e-2);
  EXPECT_GT(a.cce_gap[a.cce_gap.size() - 2].mean_per_user, 1e-2);
  EXPECT_EQ(a.checkpoints.size(), a.cce_gap.size());
  EXPECT_EQ(a.policy.probability, b.policy.probability);
  EXPECT_EQ(a.beliefs, b.beliefs);
}

TEST(NoRegret, ThroughTheSolverSeam) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  StorageSolverOptions o;
  o.algorithm = kStorageAlgorithms.parse("cce", "algorithm");
  o.no_regret = log_spaced(20);
  const std::unique_ptr<StorageSolver> solver = make_storage_solver(o);
  EXPECT_EQ(solver->algorithm(), StorageAlgorithm::NoRegret);
  const StorageLearning a = solver->learn(game), b = no_regret_learning(game, o.no_regret);
  EXPECT_EQ(a.policy.probability, b.policy.probability);
  EXPECT_EQ(solver->checkpoint_count(game), static_cast<std::int64_t>(a.checkpoints.size()));
  // A warm start from a pure equilibrium stays there: every regret of it is ≤ 0.
  const StorageGame ex5(load_scenario(testing::source_path("scenarios/example5_2_users.toml")));
  const StorageLearning cold = no_regret_learning(ex5, log_spaced(1000));  // gap ≈ 3e-3
  const StorageLearning warm = NoRegretSolver(log_spaced(5)).learn(ex5, StorageStart::from(cold));
  EXPECT_LT(warm.cce_gap.back().mean_per_user, cold.cce_gap.back().mean_per_user);
}

TEST(NoRegret, RejectsBadOptionsNamingThem) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  auto field = [&](const NoRegretOptions& o) {
    try {
      (void)no_regret_learning(game, o);
    } catch (const SettingsError& e) {
      return e.key();
    }
    return std::string("none");
  };
  NoRegretOptions o = log_spaced(0);
  EXPECT_EQ(field(o), "iterations");
  o = log_spaced(5);
  o.cce_gap_tolerance = 0;
  EXPECT_EQ(field(o), "cce_gap_tolerance");
  o.cce_gap_tolerance = 1e-3;
  o.cce_gap = false;
  EXPECT_EQ(field(o), "cce_gap_tolerance");
  o = log_spaced(5);
  o.initial_policy.probability = {0.5, 0.5};
  EXPECT_EQ(field(o), "initial_policy");
}

TEST(NoRegret, SmgLearnNamesTheCertificateAndRepeatsItsBytes) {
  using testing::run_smg;
  namespace fs = std::filesystem;
  testing::TempDir dir;
  const std::string scenario = "'" + testing::source_path("scenarios/example3_3_users.toml") + "'";
  const std::string a = (dir / "a").string(), b = (dir / "b").string();
  for (const std::string& out : {a, b}) {
    const testing::CliResult r =
        run_smg("learn " + scenario + " --iterations 50 --algorithm cce --seed 7 --out '" + out + "' --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (const auto& e : fs::directory_iterator(a))
    EXPECT_EQ(testing::read_text(e.path()), testing::read_text(fs::path(b) / e.path().filename()))
        << e.path().filename();
  EXPECT_FALSE(fs::exists(fs::path(a) / "nashconv.csv"));
  const auto csv = testing::read_csv(fs::path(a) / "cce_gap.csv");
  ASSERT_GE(csv.size(), 2u);
  EXPECT_EQ(csv.front(), (std::vector<std::string>{"iteration", "cce_gap_sum_over_users", "cce_gap_mean_per_user",
                                                   "cce_gap_max_per_user", "method"}));
  const std::string json = testing::read_text(fs::path(a) / "learn.json");
  EXPECT_NE(json.find("\"algorithm\": \"cce\""), std::string::npos);
  EXPECT_NE(json.find("\"certificate\": \"CCE gap\""), std::string::npos);
  EXPECT_NE(json.find("\"cce_gap\": ["), std::string::npos);
  EXPECT_EQ(json.find("\"nashconv\": ["), std::string::npos);
  const testing::CliResult table = run_smg("learn " + scenario + " --iterations 50 --algorithm cce");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("CCE gap of the empirical distribution of joint play"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("RM+MDP (expected): 50 iterations, CCE gap"), std::string::npos) << table.out;
  // The pricing search against the learned CCE refuses what compares NashConv (exit 2, the flag named).
  const testing::CliResult refine = run_smg("price " + scenario + " --algorithm cce --refine nelder-mead");
  EXPECT_EQ(refine.exit_code, 2);
  EXPECT_NE(refine.err.find("refine"), std::string::npos) << refine.err;
  const testing::CliResult bound = run_smg("price " + scenario + " --algorithm cce --bound information-relaxation");
  EXPECT_EQ(bound.exit_code, 2);
  EXPECT_NE(bound.err.find("bound"), std::string::npos) << bound.err;
}

}  // namespace
}  // namespace smg
