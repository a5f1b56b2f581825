#include "smg/cli/wait_policy.hpp"

#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"

namespace smg::cli {
namespace {

// libgomp prints the settings it loaded with (OMP_DISPLAY_ENV=verbose) to stderr, once per
// load: a run that executes itself again shows them twice.
testing::CliResult run_smg_in(const std::string& environment, const std::string& args) {
  return testing::run_command(
      "env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT -u SMG_WAIT_POLICY_CHOSEN "
      "OMP_DISPLAY_ENV=verbose " +
      environment + " '" + SMG_BINARY + "' " + args);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(WaitPolicy, UnsetItIsPassiveAfterOneNewRunWithTheSameResult) {
  const testing::CliResult r = run_smg_in("", "--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(count(r.err, "OPENMP DISPLAY ENVIRONMENT BEGIN"), 2u) << r.err;
  // The second load, the one that runs: passive (no spinning).
  EXPECT_NE(r.err.rfind("GOMP_SPINCOUNT = '0'"), std::string::npos) << r.err;
  EXPECT_GT(r.err.rfind("GOMP_SPINCOUNT = '0'"), r.err.rfind("OPENMP DISPLAY ENVIRONMENT BEGIN"));
  EXPECT_EQ(r.out, testing::run_smg("--version").out);
  EXPECT_FALSE(r.out.empty());
}

TEST(WaitPolicy, AUsersChoiceIsKept) {
  for (const char* environment : {"OMP_WAIT_POLICY=active", "GOMP_SPINCOUNT=1000"}) {
    const testing::CliResult r = run_smg_in(environment, "--version");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(count(r.err, "OPENMP DISPLAY ENVIRONMENT BEGIN"), 1u) << environment << "\n" << r.err;
  }
  EXPECT_NE(run_smg_in("OMP_WAIT_POLICY=active", "--version").err.find("OMP_WAIT_POLICY = 'ACTIVE'"),
            std::string::npos);
}

TEST(WaitPolicy, ExitCodesAndMessagesStayTheSame) {
  const testing::CliResult bad_input = run_smg_in("", "solve /nonexistent/scenario.toml");
  EXPECT_EQ(bad_input.exit_code, 1);
  EXPECT_NE(bad_input.err.find("/nonexistent/scenario.toml: cannot open the scenario file"), std::string::npos);
  EXPECT_EQ(run_smg_in("", "solve").exit_code, 2);
  EXPECT_EQ(run_smg_in("", "no-such-command").exit_code, 2);
}

}  // namespace
}  // namespace smg::cli
