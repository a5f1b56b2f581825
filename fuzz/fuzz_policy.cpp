// libFuzzer target: the policy reader of smg evaluate, for the storage game of
// scenarios/example3_3_users.toml (3 users with storage).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fuzz_common.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/storage_files.hpp"
#include "smg/util/error.hpp"

namespace {
std::unique_ptr<smg::Scenario> scenario;
std::unique_ptr<smg::StorageGame> game;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  smg::fuzz::init();
  scenario =
      std::make_unique<smg::Scenario>(smg::load_scenario(smg::fuzz::source_path("scenarios/example3_3_users.toml")));
  game = std::make_unique<smg::StorageGame>(*scenario);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)smg::parse_policy(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json", *game);
  } catch (const smg::InternalError&) {
    throw;  // a bug in smg, not bad input: libFuzzer reports it
  } catch (const smg::Error&) {
  }
  return 0;
}
