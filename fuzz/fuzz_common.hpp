#pragma once
// What the fuzz targets share: a memory budget that keeps a fuzzed input's allocations
// inside libFuzzer's -rss_limit_mb (AddressSanitizer needs an unlimited address space, so
// ulimit -v cannot do it), and smg's own errors counted as the expected answer to bad input.

#include <cstdlib>
#include <string>

namespace smg::fuzz {

inline void init() { setenv("SMG_MEMORY_LIMIT_MB", "256", 1); }

inline std::string source_path(const char* relative) { return std::string(SMG_SOURCE_DIR) + "/" + relative; }

}  // namespace smg::fuzz
