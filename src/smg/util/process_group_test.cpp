#include "smg/util/process_group.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "threaded_processes.hpp"

namespace smg {
namespace {

// Each process appends its rank's terms to a running sum: the result is the one-process loop's
// (floating-point addition is not associative, so any other order would round differently).
TEST(ProcessGroup, InRankOrderContinuesEachProcessFromTheOneBefore) {
  const std::vector<double> terms{1e16, 1.0, -1e16, 1.0, 3.5, 1e-3, 7.0, -2.25, 1e16};
  double serial = 0;
  for (double x : terms) serial += x;
  for (int R : {1, 2, 3}) {
    std::vector<double> result(static_cast<std::size_t>(R));
    testing::run_processes(R, [&](const ProcessGroup& group, int rank) {
      const ProcessPart part = process_part(static_cast<std::int64_t>(terms.size()), rank, R);
      double sum = 0;
      in_rank_order(group, std::span(&sum, 1), [&](std::span<double> x) {
        for (std::int64_t j = part.first; j < part.first + part.count; ++j) x[0] += terms[static_cast<std::size_t>(j)];
      });
      result[static_cast<std::size_t>(rank)] = sum;
    });
    for (double x : result) EXPECT_EQ(x, serial) << R << " processes";
  }
}

TEST(ProcessGroup, ProcessesOnThisThreadIsThatThreadsGroupOnly) {
  EXPECT_EQ(processes().size(), 1);
  testing::run_as_processes(3, [](int rank) {
    EXPECT_EQ(processes().size(), 3);
    EXPECT_EQ(processes().rank(), rank);
  });
  EXPECT_EQ(processes().size(), 1);
}

}  // namespace
}  // namespace smg
