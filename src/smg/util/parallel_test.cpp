#include "smg/util/parallel.hpp"

#include <gtest/gtest.h>

#include <new>
#include <vector>

#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

// An exception inside a parallel region would end the process (std::terminate); through
// ParallelErrors (which parallel_for runs every body in) it reaches the caller after the region.
TEST(ParallelErrors, TheFirstExceptionOfAParallelLoopIsRethrownAfterIt) {
  const int threads = parallel_threads();
  set_parallel_threads(2);
  std::vector<int> done(1000, 0);
  struct Scratch {
    std::vector<double> buffer;  // allocated inside the body only
  };
  auto run = [&] {
    parallel_for_with<Scratch>(0, 1000, true, Schedule::Static, [&](Scratch& scratch, std::int64_t i) {
      if (i == 37) throw std::bad_alloc();
      scratch.buffer.assign(4, 1.0);
      done[static_cast<std::size_t>(i)] = 1;
    });
  };
  EXPECT_THROW(run(), std::bad_alloc);
  set_parallel_threads(threads);
  EXPECT_EQ(done[37], 0);
  EXPECT_EQ(done[0], 1);
}

TEST(ParallelErrors, NothingIsThrownWhenNoIterationFails) {
  ParallelErrors errors;
  int sum = 0;
  for (int i = 0; i < 100; ++i) errors.run([&] { sum += i; });
  EXPECT_NO_THROW(errors.rethrow());
  EXPECT_EQ(sum, 4950);
}

}  // namespace
}  // namespace smg
