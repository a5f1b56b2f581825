#include "smg/app/learn.hpp"

#include <gtest/gtest.h>

#include <chrono>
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

}  // namespace
}  // namespace smg::app
