#include "smg/app/progress.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace smg::app {
namespace {

/// A clock that shows `now` seconds, set by the test.
struct FakeClock {
  double now = 0;
  ProgressClock clock() {
    return [this] {
      return std::chrono::steady_clock::time_point(
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(now)));
    };
  }
};

ProgressEvent step(const char* task, std::int64_t done, std::int64_t total) { return {task, done, total, std::nullopt}; }

TEST(ProgressTiming, ElapsedRateAndRemainingCountFromThePhase) {
  FakeClock t;
  std::vector<ProgressEvent> seen;
  const ProgressCallback timed = with_timing([&](const ProgressEvent& e) { seen.push_back(e); }, t.clock());
  t.now = 100;
  timed({"pricing the grid", 0, 0, {}, true});
  t.now = 110;  // the first of 4 points took 10 s
  timed(step("pricing grid point", 1, 4));
  t.now = 130;  // 3 points in 30 s: 10 s each, one left
  timed(step("pricing grid point", 3, 4));
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_FALSE(seen[0].remaining_seconds);
  EXPECT_DOUBLE_EQ(seen[1].elapsed_seconds, 10);
  EXPECT_DOUBLE_EQ(*seen[1].steps_per_second, 0.1);
  EXPECT_DOUBLE_EQ(*seen[1].remaining_seconds, 30);
  EXPECT_DOUBLE_EQ(seen[2].elapsed_seconds, 30);
  EXPECT_DOUBLE_EQ(*seen[2].remaining_seconds, 10);
  EXPECT_EQ(seen[2].task, "pricing grid point");  // the event is forwarded as it was sent
  EXPECT_EQ(seen[2].done, 3);
}

TEST(ProgressTiming, ACountWithoutPhaseStartsAtItsFirstStepAndRestartsWhenDoneFalls) {
  FakeClock t;
  std::vector<ProgressEvent> seen;
  const ProgressCallback timed = with_timing([&](const ProgressEvent& e) { seen.push_back(e); }, t.clock());
  t.now = 5;
  timed(step("FP+MDP iteration", 10, 110));  // the clock starts here: no rate yet
  t.now = 7;
  timed(step("FP+MDP iteration", 30, 110));  // 20 iterations in 2 s, 80 left: 8 s
  t.now = 8;
  timed(step("FP+MDP iteration", 5, 110));  // a new count of the same task
  t.now = 9;
  timed(step("FP+MDP iteration", 15, 110));
  t.now = 10;
  timed(step("FIP iteration", 7, 0));  // another task, total unknown
  t.now = 12;
  timed(step("FIP iteration", 9, 0));
  ASSERT_EQ(seen.size(), 6u);
  EXPECT_FALSE(seen[0].steps_per_second);
  EXPECT_DOUBLE_EQ(seen[0].elapsed_seconds, 0);
  EXPECT_DOUBLE_EQ(*seen[1].remaining_seconds, 8);
  EXPECT_FALSE(seen[2].steps_per_second);
  EXPECT_DOUBLE_EQ(*seen[3].steps_per_second, 10);
  EXPECT_DOUBLE_EQ(*seen[3].remaining_seconds, 9.5);
  EXPECT_FALSE(seen[4].steps_per_second);
  EXPECT_DOUBLE_EQ(*seen[5].steps_per_second, 1);
  EXPECT_FALSE(seen[5].remaining_seconds);  // no total, no estimate
}

TEST(ProgressTiming, NoTimeNoRateAndAnEmptyCallbackStaysEmpty) {
  FakeClock t;
  std::vector<ProgressEvent> seen;
  const ProgressCallback timed = with_timing([&](const ProgressEvent& e) { seen.push_back(e); }, t.clock());
  timed({"phase", 0, 0, {}, true});
  timed(step("point", 1, 2));  // at the same instant: no rate, no division by 0
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_FALSE(seen[1].steps_per_second);
  EXPECT_FALSE(seen[1].remaining_seconds);
  EXPECT_FALSE(with_timing({}));
}

}  // namespace
}  // namespace smg::app
