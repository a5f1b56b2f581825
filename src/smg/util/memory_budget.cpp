#include "smg/util/memory_budget.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "smg/util/error.hpp"

namespace smg {

namespace {

/// The process's current address-space size (VmSize), 0 if unknown.
std::uint64_t address_space_in_use() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long long pages = 0;
  const int read = std::fscanf(f, "%llu", &pages);
  std::fclose(f);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  return read == 1 && page_size > 0 ? pages * static_cast<std::uint64_t>(page_size) : 0;
}

}  // namespace

MemoryBudget memory_budget() {
  MemoryBudget budget{std::uint64_t{8} << 30, "8 GB (physical memory unknown)"};
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page_size > 0)
    budget = {static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size) / 10 * 8,
              "80 % of physical memory"};
  const std::pair<int, const char*> limits[] = {{RLIMIT_AS, "the address-space limit (ulimit -v)"},
                                                {RLIMIT_DATA, "the data-segment limit (ulimit -d)"}};
  for (const auto& [resource, name] : limits) {
    rlimit limit{};
    if (getrlimit(resource, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) continue;
    const std::uint64_t cap = static_cast<std::uint64_t>(limit.rlim_cur);
    const std::uint64_t used = address_space_in_use();
    const std::uint64_t left = cap > used ? cap - used : 0;
    if (left < budget.bytes)
      budget = {left, fmt::format("{} of {:.3g} GB less the {:.3g} GB in use", name, static_cast<double>(cap) / 1e9,
                                  static_cast<double>(used) / 1e9)};
  }
  if (const char* mb = std::getenv("SMG_MEMORY_LIMIT_MB")) {
    char* end = nullptr;
    const unsigned long long limit = std::strtoull(mb, &end, 10);
    if (end != mb && *end == 0 && limit < (std::uint64_t{1} << 40) && (limit << 20) < budget.bytes)
      budget = {limit << 20, fmt::format("SMG_MEMORY_LIMIT_MB = {}", limit)};
  }
  return budget;
}

void require_memory(long double bytes, const std::string& what, const std::string& key, const std::string& advice) {
  const MemoryBudget budget = memory_budget();
  if (bytes > static_cast<long double>(budget.bytes))
    throw Error(key, fmt::format("{} would take about {:.3g} GB of memory, more than the {:.3g} GB available ({}){}{}",
                                 what, static_cast<double>(bytes / 1e9), static_cast<double>(budget.bytes) / 1e9,
                                 budget.source, advice.empty() ? "" : "; ", advice));
}

void require_memory_of_setting(long double bytes, const std::string& what, const std::string& key,
                               const std::string& advice) {
  try {
    require_memory(bytes, what, key, advice);
  } catch (const Error& e) {
    throw SettingsError(key, e.detail());
  }
}

}  // namespace smg
