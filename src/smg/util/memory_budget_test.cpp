#include "smg/util/memory_budget.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "smg/util/error.hpp"

namespace smg {
namespace {

// The budget was 80 % of physical memory whatever ulimit said: under a limit, the limit
// (less what is in use) bounds it. Checked in a child process, which may lower its limit.
TEST(MemoryBudget, FollowsTheAddressSpaceLimit) {
  const MemoryBudget unlimited = memory_budget();
  EXPECT_GT(unlimited.bytes, 0u);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    rlimit current{};
    getrlimit(RLIMIT_AS, &current);
    // 2 GB more than this process uses now, or the existing limit if smaller.
    const MemoryBudget before = memory_budget();
    rlimit lower{std::uint64_t{2} << 30, current.rlim_max};
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    unsigned long long pages = 0;
    if (!f || std::fscanf(f, "%llu", &pages) != 1) _exit(10);
    std::fclose(f);
    lower.rlim_cur += pages * static_cast<std::uint64_t>(sysconf(_SC_PAGE_SIZE));
    if (lower.rlim_cur >= before.bytes) _exit(0);  // the limit would not be the smaller bound
    if (setrlimit(RLIMIT_AS, &lower) != 0) _exit(11);
    const MemoryBudget b = memory_budget();
    if (b.source.find("ulimit -v") == std::string::npos) _exit(12);
    if (b.bytes > (std::uint64_t{2} << 30) || b.bytes < (std::uint64_t{1} << 30)) _exit(13);
    try {
      require_memory(3e9, "a test", "key");
      _exit(14);
    } catch (const Error& e) {
      if (std::string(e.what()).find("key: a test would take about 3 GB of memory, more than the") != 0) _exit(15);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(MemoryBudget, FollowsSmgMemoryLimitMb) {
  setenv("SMG_MEMORY_LIMIT_MB", "100", 1);
  const MemoryBudget b = memory_budget();
  unsetenv("SMG_MEMORY_LIMIT_MB");
  EXPECT_EQ(b.bytes, std::uint64_t{100} << 20);
  EXPECT_EQ(b.source, "SMG_MEMORY_LIMIT_MB = 100");
}

}  // namespace
}  // namespace smg
