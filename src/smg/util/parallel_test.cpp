#include "smg/util/parallel.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <new>
#include <vector>

namespace smg {
namespace {

// An exception inside an OpenMP region would end the process (std::terminate); through
// ParallelErrors it reaches the caller after the region.
TEST(ParallelErrors, TheFirstExceptionOfAParallelLoopIsRethrownAfterIt) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  std::vector<int> done(1000, 0);
  auto run = [&] {
    ParallelErrors errors;
#pragma omp parallel
    {
      std::vector<double> buffer;  // allocated inside the body only
#pragma omp for schedule(static)
      for (int i = 0; i < 1000; ++i)
        errors.run([&] {
          if (i == 37) throw std::bad_alloc();
          buffer.assign(4, 1.0);
          done[static_cast<std::size_t>(i)] = 1;
        });
    }
    errors.rethrow();
  };
  EXPECT_THROW(run(), std::bad_alloc);
  omp_set_num_threads(threads);
  EXPECT_EQ(done[37], 0);
  EXPECT_EQ(done[0], 1);
}

TEST(ParallelErrors, NothingIsThrownWhenNoIterationFails) {
  ParallelErrors errors;
  int sum = 0;
#pragma omp parallel for reduction(+ : sum)
  for (int i = 0; i < 100; ++i) errors.run([&] { sum += i; });
  EXPECT_NO_THROW(errors.rethrow());
  EXPECT_EQ(sum, 4950);
}

}  // namespace
}  // namespace smg
