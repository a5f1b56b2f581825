#include "smg/storage_game/storage_solver.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

FictitiousPlayOptions small_run(FictitiousPlayVariant variant) {
  FictitiousPlayOptions o;
  o.iterations = 60;
  o.variant = variant;
  o.seed = 3;
  o.checkpoint_every = 0;
  return o;
}

void expect_same_learning(const StorageLearning& a, const StorageLearning& b) {
  EXPECT_EQ(a.policy.probability, b.policy.probability);
  EXPECT_EQ(a.beliefs, b.beliefs);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.checkpoints, b.checkpoints);
  ASSERT_EQ(a.nashconv.size(), b.nashconv.size());
  for (std::size_t k = 0; k < a.nashconv.size(); ++k) {
    EXPECT_EQ(a.nashconv[k].iteration, b.nashconv[k].iteration);
    EXPECT_EQ(a.nashconv[k].sum_over_users, b.nashconv[k].sum_over_users);
  }
  EXPECT_EQ(a.brief_report(), b.brief_report());
}

TEST(StorageSolver, TheFpSolverLearnsWhatFictitiousPlayLearns) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected}) {
    SCOPED_TRACE(to_string(variant));
    const FictitiousPlayOptions o = small_run(variant);
    const std::unique_ptr<StorageSolver> solver =
        make_storage_solver({kStorageAlgorithms.parse("fp", "algorithm"), o, {}, {}});
    EXPECT_EQ(solver->algorithm(), StorageAlgorithm::FictitiousPlay);
    std::vector<NashConvPoint> seen;
    std::size_t progress = 0;
    const StorageLearning through_seam = solver->learn(
        game, {},
        {[&](std::size_t done, std::size_t) { progress = done; }, [&](const NashConvPoint& p) { seen.push_back(p); }});
    const StorageLearning direct = fictitious_play(game, o);
    expect_same_learning(through_seam, direct);
    EXPECT_EQ(through_seam.algorithm, StorageAlgorithm::FictitiousPlay);
    EXPECT_EQ(through_seam.solver, "FP+MDP");
    EXPECT_EQ(through_seam.variant, to_string(variant));
    EXPECT_EQ(progress, 60u);
    ASSERT_EQ(seen.size(), direct.nashconv.size());
    for (std::size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k].sum_over_users, direct.nashconv[k].sum_over_users);
    EXPECT_EQ(solver->checkpoint_count(game), static_cast<std::int64_t>(direct.checkpoints.size()));

    // A warm start through the seam is FP's initial policy, beliefs and step offset.
    FictitiousPlayOptions warm = o;
    warm.initial_policy = direct.policy;
    warm.initial_beliefs = direct.beliefs;
    warm.step_offset = 60;
    expect_same_learning(solver->learn(game, StorageStart::from(direct, 60)), fictitious_play(game, warm));
  }
}

TEST(StorageSolver, TheOmdSolverLearnsWhatMirrorDescentLearns) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  MirrorDescentOptions o;
  o.iterations = 20;
  o.checkpoint_every = 5;
  const std::unique_ptr<StorageSolver> solver = make_storage_solver({StorageAlgorithm::MirrorDescent, {}, o, {}});
  EXPECT_EQ(solver->algorithm(), StorageAlgorithm::MirrorDescent);
  EXPECT_EQ(solver->checkpoint_count(game), 5);
  const StorageLearning a = solver->learn(game), b = mirror_descent(game, o);
  EXPECT_EQ(a.policy.probability, b.policy.probability);
  EXPECT_EQ(a.solver, "OMD+MDP");
  EXPECT_EQ(a.algorithm, StorageAlgorithm::MirrorDescent);
}

TEST(StorageSolver, AlgorithmsAreNamedByOneTable) {
  EXPECT_EQ(kStorageAlgorithms.name(StorageAlgorithm::FictitiousPlay), "fp");
  EXPECT_EQ(kStorageAlgorithms.name(StorageAlgorithm::MirrorDescent), "omd");
  EXPECT_EQ(kStorageAlgorithms.choices(), "fp, omd or cce");
  try {
    (void)kStorageAlgorithms.parse("mirror-descent", "algorithm");
    FAIL() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_NE(std::string(e.what()).find("algorithm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be fp, omd or cce"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace smg
