#include "smg/util/parallel_for.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace smg {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnceWithEitherSchedule) {
  for (Schedule schedule : {Schedule::Static, Schedule::Dynamic})
    for (bool parallel : {false, true}) {
      std::vector<int> visits(1001, 0);
      parallel_for(0, 1001, parallel, schedule, [&](std::int64_t i) { ++visits[static_cast<std::size_t>(i)]; });
      for (int v : visits) EXPECT_EQ(v, 1);
    }
  parallel_for(5, 5, true, [](std::int64_t) { FAIL() << "an empty range runs no body"; });
}

TEST(ParallelFor, RethrowsTheFirstExceptionAfterTheLoopWithEitherSchedule) {
  for (Schedule schedule : {Schedule::Static, Schedule::Dynamic})
    EXPECT_THROW(parallel_for(0, 500, true, schedule,
                              [](std::int64_t i) {
                                if (i % 97 == 3) throw std::runtime_error("body");
                              }),
                 std::runtime_error);
}

TEST(ParallelReduce, EqualsTheSerialFoldForAnyNumberOfThreads) {
  const int threads = parallel_threads();
  std::vector<std::int64_t> x(100'003);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<std::int64_t>((i * 7919) % 1013) - 500;
  std::int64_t sum = 0, most = 0;
  for (std::int64_t v : x) sum += v, most = std::max(most, v);
  for (int t : {1, 2, 3, 8}) {
    set_parallel_threads(t);
    auto term = [&](std::int64_t i) { return x[static_cast<std::size_t>(i)]; };
    EXPECT_EQ(parallel_reduce(0, static_cast<std::int64_t>(x.size()), true, std::int64_t{0}, term, std::plus<>()), sum);
    EXPECT_EQ(parallel_reduce(0, static_cast<std::int64_t>(x.size()), true, std::int64_t{0}, term,
                              [](std::int64_t a, std::int64_t b) { return std::max(a, b); }),
              most);
  }
  set_parallel_threads(threads);
  EXPECT_EQ(parallel_reduce(
                3, 3, true, 42, [](std::int64_t) { return 0; }, std::plus<>()),
            42);
}

// The seam is enforceable: no source file of the library, the tests, the benchmarks, the fuzz
// targets or the Python module has an OpenMP pragma except this one's header.
TEST(ParallelFor, IsTheOnlyPlaceWithAnOpenMpPragma) {
  const std::filesystem::path root = SMG_SOURCE_DIR;
  const std::filesystem::path seam = root / "src/smg/util/parallel_for.hpp";
  std::vector<std::string> found;
  std::size_t files = 0;
  for (const char* folder : {"src", "python", "bench", "fuzz", "tests"}) {
    if (!std::filesystem::exists(root / folder)) continue;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root / folder)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp" && ext != ".h" && ext != ".cc")) continue;
      ++files;
      if (entry.path() == seam) continue;
      std::ifstream in(entry.path());
      std::string line;
      for (int number = 1; std::getline(in, line); ++number) {
        std::istringstream words(line);
        std::string first, second;
        words >> first >> second;
        if (first == "#pragma" && second.rfind("omp", 0) == 0)
          found.push_back(std::filesystem::relative(entry.path(), root).string() + ":" + std::to_string(number));
      }
    }
  }
  EXPECT_GT(files, 100u) << "the sources were not found under " << root;
  EXPECT_TRUE(found.empty()) << "OpenMP pragmas outside util/parallel_for.hpp (use parallel_for): "
                             << ::testing::PrintToString(found);
}

}  // namespace
}  // namespace smg
