// libFuzzer target: the CSV time-series reader (columns "time" and "value", as the seeds).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "smg/renewables/time_series.hpp"
#include "smg/util/error.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  smg::fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)smg::parse_time_series(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.csv",
                                 {"time", "value"});
  } catch (const smg::InternalError&) {
    throw;  // a bug in smg, not bad input: libFuzzer reports it
  } catch (const smg::Error&) {
  }
  return 0;
}
