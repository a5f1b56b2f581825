#include "smg/storage_game/storage_learning.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace smg {
namespace {

// The count that memory estimates use is the size of the schedule, without allocating it.
TEST(StorageLearning, CheckpointCountIsTheScheduleSize) {
  for (std::int64_t iterations : {1, 2, 9, 10, 11, 25, 99, 100, 101, 1000, 12345})
    for (std::int64_t every : {0, 1, 2, 3, 10, 7, 1000, 5000})
      EXPECT_EQ(learning_checkpoint_count(iterations, every),
                static_cast<std::int64_t>(learning_checkpoints(iterations, every).size()))
          << iterations << " every " << every;
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(learning_checkpoint_count(kMax, 0), static_cast<std::int64_t>(learning_checkpoints(kMax, 0).size()));
  EXPECT_EQ(learning_checkpoint_count(kMax, kMax / 2), 4);
  EXPECT_EQ(learning_checkpoint_count(300'000'000, 1), 300'000'001);
}

TEST(StorageLearning, BriefReportNamesTheSolverAndItsVariant) {
  StorageLearning r;
  r.variant = "expected";
  r.iterations = 7;
  EXPECT_EQ(r.brief_report(), "FP+MDP (expected): 7 iterations, NashConv not computed");
}

}  // namespace
}  // namespace smg
