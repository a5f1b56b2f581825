#include "smg/storage_game/mirror_descent.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "cli_runner.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/storage_solver.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

double nashconv_at(const StorageLearning& r, std::int64_t k) {
  for (const NashConvPoint& p : r.nashconv)
    if (p.iteration == k) return p.mean_per_user;
  ADD_FAILURE() << "no checkpoint at iteration " << k;
  return 0;
}

MirrorDescentOptions log_spaced(std::int64_t iterations, double learning_rate = 1) {
  MirrorDescentOptions o;
  o.iterations = iterations;
  o.learning_rate = learning_rate;
  o.checkpoint_every = 0;
  return o;
}

// Without storage the lifted G2 equilibrium (the potential maximiser) is the game's equilibrium:
// OMD's policy gets every user G2's value V̂_i and E[d_i | t, e] = d*_i(t, e).
TEST(MirrorDescent, FindsTheDemandGameEquilibriumWithoutStorage) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const Scenario s = testing::tiny_scenario(seed, {3, 2, 3, 0, 3, 0, 3, false, false});
    const StorageGame game(s);
    const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
    const StorageLearning r = mirror_descent(game, log_spaced(2000));
    EXPECT_LE(r.nashconv.back().mean_per_user, 1e-6);
    const LatticePass pass = lattice_pass(game, r.policy);
    const std::size_t S = static_cast<std::size_t>(game.stages() * game.levels());
    for (std::size_t i = 0; i < game.classes(); ++i) {
      EXPECT_NEAR(pass.value(game, i), g2.values[i], 1e-4);
      for (std::size_t st = 0; st < S; ++st) {
        if (pass.reach[st] == 0) continue;
        EXPECT_NEAR(pass.own_demand[i * S + st] / pass.reach[st], g2.demands(st, i), 1e-2) << i << " " << st;
      }
    }
  }
}

// η = 5: on these games the equilibrium is pure and a larger step gets there faster.
TEST(MirrorDescent, NashConvFallsBelowOneMillionthWithStorage) {
  for (const char* file : {"scenarios/example5_2_users.toml", "scenarios/example3_3_users.toml"}) {
    SCOPED_TRACE(file);
    const StorageGame game(load_scenario(testing::source_path(file)));
    const StorageLearning r = mirror_descent(game, log_spaced(1000, 5));
    ASSERT_EQ(r.nashconv.size(), r.checkpoints.size());
    EXPECT_EQ(r.algorithm, StorageAlgorithm::MirrorDescent);
    EXPECT_TRUE(r.nashconv.back().certificate) << r.nashconv.back().method;
    EXPECT_GT(nashconv_at(r, 0), nashconv_at(r, 10));
    EXPECT_GT(nashconv_at(r, 10), nashconv_at(r, 100) - 1e-12);
    EXPECT_LE(nashconv_at(r, 1000), 1e-6);
    // The trend: every decade's last checkpoint below the one before.
    for (std::int64_t k : {10, 100, 1000}) EXPECT_LE(nashconv_at(r, k), nashconv_at(r, k / 10) + 1e-12) << k;
    for (std::size_t i = 0; i < game.classes(); ++i)
      for (int b = 0; b < game.storage_levels(i); ++b) {
        const double* pi = r.policy.probability.data() + game.probability_index(i, 1, 0, b);
        double sum = 0;
        for (int k = 0; k < game.action_count(i, 1, 0, b); ++k) sum += pi[k];
        EXPECT_NEAR(sum, 1, 1e-12);
      }
  }
}

TEST(MirrorDescent, StopsAtTheToleranceAndIsDeterministic) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  MirrorDescentOptions o = log_spaced(1000);
  o.checkpoint_every = 1;
  o.nashconv_tolerance = 1e-4;
  const StorageLearning a = mirror_descent(game, o), b = mirror_descent(game, o);
  EXPECT_TRUE(a.converged);
  EXPECT_LT(a.iterations, 1000);
  EXPECT_LE(a.nashconv.back().mean_per_user, 1e-4);
  EXPECT_EQ(a.checkpoints.size(), a.nashconv.size());
  EXPECT_EQ(a.policy.probability, b.policy.probability);
  EXPECT_EQ(a.beliefs, b.beliefs);
}

TEST(MirrorDescent, AWarmStartFromAnEquilibriumStaysThere) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  const StorageLearning cold = mirror_descent(game, log_spaced(300));
  const std::unique_ptr<StorageSolver> solver =
      make_storage_solver({StorageAlgorithm::MirrorDescent, {}, log_spaced(5), {}});
  const StorageLearning warm = solver->learn(game, StorageStart::from(cold));
  EXPECT_LE(warm.nashconv.front().mean_per_user, 1.01 * cold.nashconv.back().mean_per_user + 1e-12);
  EXPECT_LE(warm.nashconv.back().mean_per_user, 1.01 * cold.nashconv.back().mean_per_user + 1e-12);
}

TEST(MirrorDescent, RejectsBadOptionsNamingThem) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  for (double rate : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    MirrorDescentOptions o = log_spaced(5, rate);
    try {
      mirror_descent(game, o);
      FAIL() << "no error for " << rate;
    } catch (const SettingsError& e) {
      EXPECT_EQ(e.key(), "omd_learning_rate") << e.what();
    }
  }
  MirrorDescentOptions o = log_spaced(0);
  EXPECT_THROW(mirror_descent(game, o), SettingsError);
  o = log_spaced(5);
  o.initial_policy.probability = {0.5, 0.5};
  EXPECT_THROW(mirror_descent(game, o), SettingsError);
}

TEST(MirrorDescent, SmgLearnWritesWhatFpWritesAndSaysOmd) {
  using testing::run_smg;
  namespace fs = std::filesystem;
  testing::TempDir dir;
  const std::string scenario = "'" + testing::source_path("scenarios/example3_3_users.toml") + "'";
  const std::string fp = (dir / "fp").string(), omd = (dir / "omd").string(), again = (dir / "again").string();
  ASSERT_EQ(run_smg("learn " + scenario + " --iterations 50 --out '" + fp + "' --quiet").exit_code, 0);
  const testing::CliResult r = run_smg(
      "learn " + scenario + " --iterations 50 --algorithm omd --omd-learning-rate 2 --out '" + omd + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_smg("learn " + scenario + " --iterations 50 --algorithm omd --omd-learning-rate 2 --out '" + again +
                    "' --quiet")
                .exit_code,
            0);
  auto files = [](const fs::path& p) {
    std::set<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(p)) out.insert(fs::relative(e.path(), p).string());
    return out;
  };
  EXPECT_EQ(files(fp), files(omd));
  for (const std::string& f : files(omd)) {
    if (!fs::is_regular_file(fs::path(omd) / f)) continue;
    EXPECT_EQ(testing::read_text(fs::path(omd) / f), testing::read_text(fs::path(again) / f)) << f;
  }
  const std::string json = testing::read_text(fs::path(omd) / "learn.json");
  EXPECT_NE(json.find("\"algorithm\": \"omd\""), std::string::npos) << json.substr(0, 2000);
  EXPECT_NE(json.find("\"omd_learning_rate\": 2"), std::string::npos);
  EXPECT_EQ(testing::read_csv(fs::path(fp) / "nashconv.csv").front(),
            testing::read_csv(fs::path(omd) / "nashconv.csv").front());
  const testing::CliResult bad =
      run_smg("learn " + scenario + " --algorithm omd --omd-learning-rate 0 --out '" + again + "2' --quiet");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--omd-learning-rate"), std::string::npos) << bad.err;
}


// As FictitiousPlay.AShardedRunHoldsOnlyItsClassesAndKeepsTheBitsOfOneProcess, for OMD.
TEST(MirrorDescent, AShardedRunHoldsOnlyItsClassesAndKeepsTheBitsOfOneProcess) {
  const StorageGame game(testing::tiny_scenario(8, {31, 3, 2, 0, 2, 2, 3, false, false}));
  MirrorDescentOptions o;
  o.iterations = 7;
  o.checkpoint_every = 2;
  o.nashconv_options.best_response = BestResponseClass::MarkovMdp;
  const StorageLearning serial = mirror_descent(game, o);
  o.shard = true;
  for (int R : {2, 3}) {
    const ClassShards shards = shard_classes(game, R);
    std::vector<StorageLearning> part(static_cast<std::size_t>(R));
    testing::run_as_processes(R, [&](int r) { part[static_cast<std::size_t>(r)] = mirror_descent(game, o); });
    std::vector<double> policy;
    for (int r = 0; r < R; ++r) {
      const StorageLearning& p = part[static_cast<std::size_t>(r)];
      EXPECT_EQ(p.policy.probability.size(), game.window(shards.first(r), shards.last(r)).probabilities());
      policy.insert(policy.end(), p.policy.probability.begin(), p.policy.probability.end());
      ASSERT_EQ(p.nashconv.size(), serial.nashconv.size());
      for (std::size_t c = 0; c < serial.nashconv.size(); ++c)
        EXPECT_EQ(p.nashconv[c].sum_over_users, serial.nashconv[c].sum_over_users);
      ASSERT_EQ(p.traces.size(), serial.traces.size());
      for (std::size_t j = 0; j < serial.traces.size(); ++j)
        EXPECT_EQ(p.traces[j].probabilities, serial.traces[j].probabilities);
    }
    EXPECT_EQ(policy, serial.policy.probability) << R << " processes";
  }
}

}  // namespace
}  // namespace smg
