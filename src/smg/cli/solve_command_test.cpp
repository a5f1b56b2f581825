// Bad input through the CLI: a clear message naming the file, line and key, exit code 1,
// and no output directory. Then the bundled Example 2 + 4 end to end.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace smg {
namespace {

using testing::run_smg;
using testing::TempDir;

const std::string kValid = R"(name = "validation base"
[renewables]
forecast = [10, 20]
levels = [2, 0]
transition = [[0.5, 0.5], [0.25, 0.75]]

[pricing]
alpha = 2
beta = 1
gamma1 = 1
gamma2 = 1

[leader]
unit_cost = 1
penalty = 0.1
target = 5

[[users]]
theta = [1.5, 2.0]
dmax = 3
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the base scenario";
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

struct BadInput {
  std::string name;
  std::string scenario;
  std::vector<std::string> message_parts;  // each must appear in stderr
};

std::vector<BadInput> bad_inputs() {
  return {
      {"missing key", replaced(kValid, "levels = [2, 0]\n", ""), {"bad.toml:", "renewables.levels", "is missing"}},
      {"unknown key",
       replaced(kValid, "transition =", "transtion ="),
       {"bad.toml:5:", "renewables.transtion", "unknown key", "did you mean 'transition'"}},
      {"row sum",
       replaced(kValid, "[0.25, 0.75]", "[0.25, 0.73]"),
       {"bad.toml:5:", "renewables.transition[1]", "sums to 0.98", "must sum to 1"}},
      {"negative entry",
       replaced(kValid, "[0.5, 0.5], [0.25", "[1.5, -0.5], [0.25"),
       {"renewables.transition[0][1]", "negative"}},
      {"row length vs levels",
       replaced(kValid, "[0.5, 0.5], [0.25, 0.75]", "[0.5, 0.5, 0], [0.25, 0.75, 0]"),
       {"renewables.transition[0]", "has 3 entries, must have 2"}},
      {"initial length",
       replaced(kValid, "levels = [2, 0]", "levels = [2, 0]\ninitial = [1]"),
       {"renewables.initial", "has 1 entries, must have 2"}},
      {"matrices vs T",
       replaced(replaced(kValid, "forecast = [10, 20]", "forecast = [10, 20, 30, 40]"),
                "transition = [[0.5, 0.5], [0.25, 0.75]]",
                "transition = [[[0.5, 0.5], [0.25, 0.75]], [[0.5, 0.5], [0.25, 0.75]]]"),
       {"renewables.transition", "has 2 matrices", "T−1 = 3"}},
      {"theta list vs count",
       replaced(kValid, "theta = [1.5, 2.0]", "count = 3\ntheta = [1.5, 2.0]"),
       {"users[0].theta", "has 2 values but count = 3"}},
      {"alpha <= 0",
       replaced(kValid, "alpha = 2", "alpha = 0"),
       {"bad.toml:8:", "pricing.alpha", "must be a finite number > 0"}},
      {"beta < 0", replaced(kValid, "beta = 1", "beta = -1"), {"pricing.beta", "> 0"}},
      {"gamma1 <= 0", replaced(kValid, "gamma1 = 1", "gamma1 = 0"), {"pricing.gamma1", "> 0"}},
      {"gamma2 <= 0", replaced(kValid, "gamma2 = 1", "gamma2 = -0.5"), {"pricing.gamma2", "> 0"}},
      {"theta <= 0",
       replaced(kValid, "theta = [1.5, 2.0]", "theta = [1.5, -2.0]"),
       {"bad.toml:19:", "users[0].theta[1]", "θ must be a finite number > 0"}},
      {"nan", replaced(kValid, "forecast = [10, 20]", "forecast = [10, nan]"), {"renewables.forecast[1]", "finite"}},
      {"infinity", replaced(kValid, "target = 5", "target = inf"), {"leader.target", "finite"}},
      {"reachable negative energy",
       replaced(kValid, "levels = [2, 0]", "levels = [2, -15]"),
       {"renewables.forecast[0]", "< 0", "reachable"}},
      {"n e + gamma1 <= 0 where unreachable",
       replaced(replaced(kValid, "levels = [2, 0]", "levels = [2, -15]\ninitial = [1, 0]"),
                "transition = [[0.5, 0.5], [0.25, 0.75]]", "transition = [[1, 0], [0, 1]]"),
       {"pricing.gamma1", "n·e + γ1", "> 0"}},
      {"no users",
       "users = []\n" + replaced(kValid, "[[users]]\ntheta = [1.5, 2.0]\ndmax = 3\n", ""),
       {"bad.toml:1:", "users", "n ≥ 1"}},
      {"count 0", replaced(kValid, "theta = [1.5, 2.0]", "count = 0\ntheta = 1.5"), {"users[0].count", "out of range"}},
      {"dmin > dmax",
       replaced(kValid, "dmax = 3", "dmin = 4\ndmax = 3"),
       {"users[0].dmin", "dmin = 4 is greater than dmax = 3"}},
      {"cmax < dmax + bmax",
       replaced(kValid, "dmax = 3", "dmax = 3\nbmax = 2\ncmax = 4"),
       {"bad.toml", "cmax = 4 < dmax + bmax = 3 + 2"}},
      {"population too large",
       replaced(kValid, "theta = [1.5, 2.0]", "count = 1_000_000_000_000\ntheta = 1.5"),
       {"users", "GB of memory", "reduce the group counts"}},
      {"wrong type", replaced(kValid, "dmax = 3", "dmax = 3.5"), {"users[0].dmax", "must be an integer"}},
      {"bad fraction",
       replaced(kValid, "[0.5, 0.5], [0.25", "[\"1/2\", \"1/0\"], [0.25"),
       {"renewables.transition[0][1]", "not a probability"}},
      {"toml syntax", replaced(kValid, "alpha = 2", "alpha = = 2"), {"bad.toml:8:", "not valid TOML"}},
      {"utility table for the demand game",
       replaced(kValid, "theta = [1.5, 2.0]", "count = 2\nutility = [0, 1, 1.5, 1.8]"),
       {"bad.toml: users", "utility table", "smg learn"}},
      {"unknown distribution",
       replaced(kValid, "theta = [1.5, 2.0]", "count = 5\ntheta = { distribution = \"gamma\", seed = 1 }"),
       {"users[0].theta.distribution", "\"gamma\" is not known"}},
  };
}

TEST(SolveCommand, EveryBadInputGetsAClearMessageExitCodeOneAndNoOutput) {
  for (const BadInput& bad : bad_inputs()) {
    for (const std::string command : {"solve", "price"}) {
      // smg price prices a scenario G2 does not cover against the storage game G1
      // (docs/pricing.md; tests/price_cli_test.cpp): not bad input there.
      if (command == "price" && (bad.name == "utility table for the demand game" || bad.name == "cmax < dmax + bmax"))
        continue;
      TempDir dir;
      testing::write_text(dir / "bad.toml", bad.scenario);
      const auto out = dir / "out";
      const testing::CliResult r =
          run_smg(command + " '" + (dir / "bad.toml").string() + "' --out '" + out.string() + "'");
      EXPECT_EQ(r.exit_code, 1) << bad.name << " (" << command << "): " << r.err;
      EXPECT_TRUE(r.out.empty()) << bad.name << ": wrote to stdout: " << r.out;
      EXPECT_FALSE(std::filesystem::exists(out)) << bad.name << ": the output directory appeared";
      EXPECT_EQ(r.err.rfind("smg: error: ", 0), 0u) << bad.name << ": " << r.err;
      for (const std::string& part : bad.message_parts)
        EXPECT_NE(r.err.find(part), std::string::npos)
            << bad.name << " (" << command << "): '" << part << "' not in: " << r.err;
    }
  }
}

TEST(SolveCommand, TheValidBaseScenarioIsAccepted) {
  TempDir dir;
  testing::write_text(dir / "ok.toml", kValid);
  const testing::CliResult r =
      run_smg("solve '" + (dir / "ok.toml").string() + "' --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "summary.json"));
}

TEST(SolveCommand, MissingFileAndBadOptions) {
  const testing::CliResult missing = run_smg("solve /nonexistent/scenario.toml");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/scenario.toml: cannot open"), std::string::npos) << missing.err;
  const testing::CliResult solver =
      run_smg("solve '" + testing::source_path("scenarios/example2_50_users.toml") + "' --solver simplex");
  EXPECT_NE(solver.exit_code, 0);
  EXPECT_NE(solver.err.find("--solver"), std::string::npos) << solver.err;
  const testing::CliResult list =
      run_smg("price '" + testing::source_path("scenarios/example2_50_users.toml") + "' --alpha 19,x");
  EXPECT_EQ(list.exit_code, 2);  // bad usage
  EXPECT_NE(list.err.find("--alpha"), std::string::npos) << list.err;
}

}  // namespace
}  // namespace smg

namespace smg {
namespace {

TEST(SmgCommand, VersionNamesTheReleaseAndTheGitRevision) {
  const testing::CliResult r = testing::run_smg("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("0.1.0", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("(git "), std::string::npos) << r.out;  // the tests run from a git checkout
}

TEST(SmgCommand, UsageErrorsExitTwoAndBadInputOne) {
  EXPECT_EQ(testing::run_smg("solve").exit_code, 2);                        // FILE missing
  EXPECT_EQ(testing::run_smg("frobnicate").exit_code, 2);                   // no such command
  EXPECT_EQ(testing::run_smg("solve x.toml --no-such-flag").exit_code, 2);  // no such flag
  EXPECT_EQ(testing::run_smg("solve /nonexistent.toml").exit_code, 1);      // bad input
}

}  // namespace
}  // namespace smg
