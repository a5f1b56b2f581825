#include "smg/app/learn.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"

namespace smg::app {
namespace {

// Issue 25: 3·10^8 iterations with a checkpoint at every one (a 3-user game's small tree) were
// refused only after 2 GB of checkpoints had been listed, naming classes. Now the count goes
// into the estimate before anything is allocated, and the refusal names `iterations`.
TEST(Learn, IterationsWhoseCheckpointsDoNotFitAreRefusedAtOnceNamingIterations) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  LearnSettings s;
  s.iterations = 300'000'000;
  setenv("SMG_MEMORY_LIMIT_MB", "1024", 1);
  const auto start = std::chrono::steady_clock::now();
  try {
    (void)learn(scenario, s);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "iterations") << e.what();
    EXPECT_NE(std::string(e.what()).find("`checkpoint_every`"), std::string::npos) << e.what();
  }
  unsetenv("SMG_MEMORY_LIMIT_MB");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(Learn, TheAlgorithmIsASettingNamedByItsTable) {
  LearnSettings s;
  EXPECT_EQ(s.algorithm, "fp");
  s.algorithm = "cfr";
  try {
    s.validate();
    FAIL() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "algorithm");
    EXPECT_NE(std::string(e.what()).find("must be fp"), std::string::npos) << e.what();
  }
}

// The CCE gap at scale (issue 22 §3): regret matching walks every iteration's profile along the
// bound's paths, and its bound is at least the exact (history-tree) CCE gap of the same mixture.
TEST(Learn, TheCceGapsBoundHoldsTheExactGapOfTheEmpiricalPlay) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  LearnSettings s;
  s.algorithm = "cce";
  s.iterations = 60;
  s.bound = "information-relaxation";
  s.bound_penalty = "none";
  const LearnResult r = learn(scenario, s);
  ASSERT_TRUE(r.bound);
  EXPECT_EQ(r.bound->bounds, kCceGapCertificate);
  EXPECT_FALSE(r.learning.cce_gap_bound);  // moved into the result's bound, held once
  ASSERT_FALSE(r.learning.cce_gap.empty());
  const CceGapPoint& exact = r.learning.cce_gap.back();
  ASSERT_EQ(exact.iteration, r.learning.iterations);
  ASSERT_TRUE(exact.certificate) << exact.method;  // the history tree: example 3's is small
  EXPECT_TRUE(r.bound->exact);                      // every renewable path enumerated
  EXPECT_GE(r.bound->mean_per_user, exact.mean_per_user - 1e-12);
  for (std::size_t i = 0; i < r.game.classes(); ++i) EXPECT_TRUE(std::isfinite(r.bound->gains[i]));

  // fp bounds its final policy's NashConv, as before.
  s.algorithm = "fp";
  s.bound_penalty = "markov";
  const LearnResult fp = learn(scenario, s);
  ASSERT_TRUE(fp.bound);
  EXPECT_EQ(fp.bound->bounds, kNashConvCertificate);
}

TEST(Learn, TheCceGapsBoundRefusesAPenaltyItDoesNotBuildAndWorkItCannotFinish) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  LearnSettings s;
  s.algorithm = "cce";
  s.iterations = 10;
  s.bound = "information-relaxation";  // bound_penalty markov by default
  try {
    (void)learn(scenario, s);
    ADD_FAILURE() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "bound_penalty");
    EXPECT_NE(std::string(e.what()).find("give none"), std::string::npos) << e.what();
  }
  // Each of K + 1 profiles walks every path: 10^9 iterations × 1000 paths is refused at once.
  s.bound_penalty = "none";
  s.iterations = 1'000'000'000;
  try {
    (void)learn(scenario, s);
    ADD_FAILURE() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "bound_samples");
    EXPECT_NE(std::string(e.what()).find("profiles of the mixture"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace smg::app
