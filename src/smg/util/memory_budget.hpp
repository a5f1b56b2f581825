#pragma once
// The memory budget: what the process may plan to use, checked before every allocation that
// grows with an input (require_memory), so that a refusal names the setting to change.

#include <cstdint>
#include <string>

namespace smg {

/// Memory the process may plan to use: the smallest of 80 % of physical memory, where a
/// limit is set (ulimit -v, ulimit -d) what RLIMIT_AS and RLIMIT_DATA leave beyond the
/// address space already in use, and $SMG_MEMORY_LIMIT_MB if set (e.g. for the fuzz
/// targets, which run under AddressSanitizer's unlimited address space).
struct MemoryBudget {
  std::uint64_t bytes = 0;
  std::string source;  ///< which bound applies, e.g. "80 % of physical memory"
};
MemoryBudget memory_budget();

/// Throws smg::Error(key, …) if `bytes` exceed the budget: "`what` would take about X GB of
/// memory, more than the Y GB available (source); `advice`".
void require_memory(long double bytes, const std::string& what, const std::string& key, const std::string& advice = "");
/// As require_memory when a setting is to blame (`iterations` for the checkpoints of a learning
/// run): throws SettingsError(key, …), which the CLI names by its flag (--iterations) and
/// refuses as bad usage (exit 2), as it refuses too many --samples.
void require_memory_of_setting(long double bytes, const std::string& what, const std::string& key,
                               const std::string& advice = "");

}  // namespace smg
