#include "smg/model/population.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "smg/model/error.hpp"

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

// Without storage: no battery (bmax = b¹ = 0, battery keys at their defaults), everything
// else as it was, own generation included; physics that are then all defaults are dropped
// (as from_groups represents a population without any).
TEST(Population, WithoutStorageKeepsEverythingButTheBatteries) {
  UserGroup sun;  // a battery with losses and own generation
  sun.count = 2;
  sun.theta = {1.5};
  sun.dmax = 2;
  sun.bmax = 3;
  sun.cmax = 4;
  sun.initial_storage = 1;
  sun.physics.charge_efficiency = 0.9;
  sun.physics.generation_share = 0.5;
  sun.key = "users[0]";
  UserGroup lossy = sun;  // the same battery, no own generation
  lossy.count = 1;
  lossy.physics.generation_share.reset();
  lossy.physics.standing_loss = 0.1;
  lossy.key = "users[1]";
  UserGroup plain;  // no battery at all
  plain.theta = {0.7};
  plain.dmin = 1;
  plain.dmax = 3;
  plain.key = "users[2]";
  const Population before = Population::from_groups({sun, lossy, plain});
  const Population after = before.without_storage();
  ASSERT_EQ(after.size(), 4u);
  EXPECT_EQ(after.bmax, std::vector<std::int32_t>(4, 0));
  EXPECT_EQ(after.initial_storage, std::vector<std::int32_t>(4, 0));
  EXPECT_EQ(after.theta, before.theta);
  EXPECT_EQ(after.dmin, before.dmin);
  EXPECT_EQ(after.dmax, before.dmax);
  EXPECT_EQ(after.cmax, before.cmax);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(after.storage_physics(i).ideal_storage()) << i;
    EXPECT_EQ(after.storage_physics(i).generation_share, before.storage_physics(i).generation_share) << i;
  }
  EXPECT_EQ(after.physics.size(), 2u) << "own generation 0.5, and none (the other two groups merged)";

  UserGroup battery_only = lossy;
  battery_only.physics.charge_efficiency = 1;
  const Population no_generation = Population::from_groups({battery_only, plain}).without_storage();
  EXPECT_TRUE(no_generation.physics.empty());
  EXPECT_TRUE(no_generation.physics_index.empty());
}

}  // namespace
}  // namespace smg
