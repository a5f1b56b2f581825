// libFuzzer target: the options of `smg chain estimate`, through the real command (CLI11
// parsing, the library's checks, estimation and every output format) on a fixed series:
// fuzz/data/pvdaq_18_days.csv, January 1-9 and February 1-9, 2012, of the bundled PVDAQ
// series. The input is the extra command-line words, one per line; --csv and --out are not
// fuzzed (no file is written anywhere), stdout goes to /dev/null.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "fuzz_common.hpp"
#include "smg/cli/commands.hpp"
#include "smg/util/error.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  smg::fuzz::init();
  if (!std::freopen("/dev/null", "w", stdout)) return 1;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> words{"smg",
                                 "chain",
                                 "estimate",
                                 "--csv",
                                 smg::fuzz::source_path("fuzz/data/pvdaq_18_days.csv"),
                                 "--time-column",
                                 "measured_on",
                                 "--value-column",
                                 "ac_power"};
  std::string word;
  for (std::size_t i = 0; i <= size; ++i) {
    if (i == size || data[i] == '\n' || data[i] == 0) {
      const bool file_option = word.starts_with("--out") || word.starts_with("--csv");
      if (!word.empty() && !file_option) words.push_back(word);
      word.clear();
      if (words.size() > 64) break;
    } else {
      word += static_cast<char>(data[i]);
    }
  }
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  CLI::App app{"smg"};
  app.require_subcommand(1);
  smg::cli::add_chain_command(app);
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::Error&) {
  } catch (const smg::InternalError&) {
    throw;  // a bug in smg, not bad input: libFuzzer reports it
  } catch (const smg::Error&) {
  }
  return 0;
}
