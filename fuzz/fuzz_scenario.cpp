// libFuzzer target: the scenario reader (TOML → validated model). Any exception but
// smg::Error, any sanitizer report, crash or hang is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  smg::fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)smg::parse_scenario(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const smg::InternalError&) {
    throw;  // a bug in smg, not bad input: libFuzzer reports it
  } catch (const smg::Error&) {
  }
  return 0;
}
