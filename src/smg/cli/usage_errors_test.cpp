// Usage errors: the smg: error: prefix, exit 2, did-you-mean for commands, flags and choices,
// and empty values refused (tests/cli_runner.hpp runs the built binary).
#include "smg/cli/usage_errors.hpp"

#include <gtest/gtest.h>

#include "cli_runner.hpp"

namespace smg::cli {
namespace {

using smg::testing::run_smg;
using smg::testing::source_path;

const std::string kExample2 = "'" + source_path("scenarios/example2_50_users.toml") + "'";
const std::string kExample3 = "'" + source_path("scenarios/example3_3_users.toml") + "'";

void expect_usage_error(const std::string& args, const std::string& message) {
  const auto r = run_smg(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("smg: error: ", 0), 0u) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(r.out, "") << args;
}

TEST(UsageErrors, AMisspeltCommandIsNamedWithTheNearestCommand) {
  expect_usage_error("sovle x", "'sovle' is not a command of smg (did you mean 'solve'?); the commands are solve,");
  expect_usage_error("solv", "'solv' is not a command of smg (did you mean 'solve'?)");
  expect_usage_error("frobnicate", "'frobnicate' is not a command of smg; the commands are");
  expect_usage_error("", "smg needs a command: solve, price, chain, report, learn, evaluate");
  expect_usage_error("chain estimat x", "'estimat' is not a command of smg chain (did you mean 'estimate'?)");
  expect_usage_error("chain", "smg chain needs a command: estimate\nRun 'smg chain --help' for the commands.");
}

TEST(UsageErrors, AMisspeltFlagIsNamedWithTheNearestFlagOfItsCommand) {
  expect_usage_error("learn " + kExample3 + " --iteration 3",
                     "--iteration is not a flag of smg learn (did you mean --iterations?)\nRun 'smg learn --help' for "
                     "the flags.");
  expect_usage_error("solve " + kExample2 + " --iterations 3", "--iterations is not a flag of smg solve");
  expect_usage_error(
      "price " + kExample2 + " --refine=bobyq",
      "--refine: \"bobyq\" is not known, must be none, nelder-mead, bobyqa, sbplx or cobyla (did you mean bobyqa?)");
}

TEST(UsageErrors, AValueOutsideTheChoicesSaysTheChoicesAndTheNearest) {
  expect_usage_error("learn " + kExample3 + " --variant Sampled",
                     "--variant: \"Sampled\" is not known, must be sampled or expected (did you mean sampled?)");
  expect_usage_error("learn " + kExample3 + " --format jsn", "--format: \"jsn\" is not known, must be table or json");
  expect_usage_error("solve " + kExample2 + " --seed -1", "--seed: value -1 is not allowed, must be ≥ 0");
}

// A script with an unset variable must not "succeed" and write nothing.
TEST(UsageErrors, AnEmptyValueIsAUsageErrorBeforeAnyWork) {
  expect_usage_error("solve " + kExample2 + " --out ''",
                     "--out: the value is empty; give one (is a shell variable unset?)");
  expect_usage_error("price " + kExample2 + " --alpha ''", "--alpha: the value is empty");
  expect_usage_error("learn " + kExample3 + " --iterations ''", "--iterations: the value is empty");
  expect_usage_error("chain estimate --csv x --value-column v --layout day-hours --time-column ''",
                     "--time-column: the value is empty");
}

TEST(UsageErrors, HelpAndVersionStillSucceed) {
  for (const std::string args : {"--help", "learn --help", "--version"}) {
    const auto r = run_smg(args);
    EXPECT_EQ(r.exit_code, 0) << args << r.err;
    EXPECT_EQ(r.err, "") << args;
  }
  // The help says the real defaults, from the options tables.
  EXPECT_NE(run_smg("learn --help").out.find("FP iterations K; ≥ 1; default 1000"), std::string::npos);
  EXPECT_NE(run_smg("price --help").out.find("FP iterations K; ≥ 1; default 20000"), std::string::npos);
}

// Lists of numbers are decimal: a subnormal is a number (and then refused as a price only by
// the price check), hexadecimal is not, and a number beyond a double says so.
TEST(UsageErrors, NumbersInListsAreDecimal) {
  expect_usage_error("price " + kExample2 + " --alpha 0x13",
                     "--alpha: \"0x13\" is not a decimal number (hexadecimal is not read); give a list such as "
                     "19,20,21");
  expect_usage_error("price " + kExample2 + " --alpha 1e400", "--alpha: \"1e400\" is beyond the range of a double");
  const auto r = run_smg("price " + kExample2 + " --alpha 5e-324 --beta 20 --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;  // a tiny α > 0 is a valid price rule
}

// The completion script lists the commands and each command's flags as declared, and bash
// completes a partial flag with it.
TEST(CompletionCommand, BashCompletesCommandsAndFlagsFromTheDeclarations) {
  const auto script = run_smg("completion bash");
  ASSERT_EQ(script.exit_code, 0) << script.err;
  EXPECT_NE(script.out.find("complete -F _smg smg"), std::string::npos);
  const auto dir = smg::testing::TempDir();
  smg::testing::write_text(dir / "smg.bash", script.out);
  const std::string bash = "bash -c 'source \"" + (dir / "smg.bash").string() +
                           "\"; COMP_WORDS=(smg learn x.toml --iter); COMP_CWORD=3; _smg; echo \"${COMPREPLY[*]}\"'";
  const auto flags = smg::testing::run_command(bash);
  EXPECT_EQ(flags.out, "--iterations\n") << flags.err;
  const std::string commands = "bash -c 'source \"" + (dir / "smg.bash").string() +
                               "\"; COMP_WORDS=(smg le); COMP_CWORD=1; _smg; echo \"${COMPREPLY[*]}\"'";
  EXPECT_EQ(smg::testing::run_command(commands).out, "learn\n");
  const std::string chain = "bash -c 'source \"" + (dir / "smg.bash").string() +
                            "\"; COMP_WORDS=(smg chain estimate --lay); COMP_CWORD=3; _smg; echo \"${COMPREPLY[*]}\"'";
  EXPECT_EQ(smg::testing::run_command(chain).out, "--layout\n");
  expect_usage_error("completion fish", "\"fish\" is not known, must be bash or zsh");
}

}  // namespace
}  // namespace smg::cli
