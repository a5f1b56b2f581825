// Reliability through the binary: --out directories written whole, interrupted runs,
// resource guards (work, memory, ulimit -v), progress off a terminal.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

const std::string kChain = R"(
[renewables]
forecast = [100, 300, 200]
levels = [50, 0, -50]
transition = [[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.3, 0.6]]
[pricing]
alpha = 200
beta = 60
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 1
penalty = 0.001
target = 10
)";

TEST(OutDirectory, ANewRunLeavesNoStaleFileOfAnEarlierOne) {
  TempDir dir;
  // FIP writes fip_trace.csv; the potential maximiser does not: it must not stay behind.
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  ASSERT_EQ(run_smg("solve " + example + " --solver fip --out " + quote(dir / "out")).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir / "out" / "fip_trace.csv"));
  ASSERT_TRUE(fs::exists(dir / "out" / ".smg-output"));
  const CliResult r = run_smg("solve " + example + " --out " + quote(dir / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "fip_trace.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  EXPECT_EQ(entries(dir.path()), 1u) << "a temporary directory is left";
}

// Issue 25.1: `smg solve proj/scen.toml --out proj` exited 0 and left only smg's files, the
// scenario and the user's notes deleted; the same for learn, price, report and --out "$PWD".
// Now each refuses before the run (exit 1, the folder as it was); a folder of smg's own
// earlier output to which the user added a file is refused too.
TEST(OutDirectory, AFolderHoldingTheUsersFilesIsRefusedAndLeftAsItWas) {
  TempDir dir;
  fs::create_directories(dir / "proj");
  fs::copy_file(source_path("scenarios/example3_3_users.toml"), dir / "proj" / "scen.toml");
  write_text(dir / "proj" / "notes.txt", "my notes");
  const std::string scen = quote(dir / "proj" / "scen.toml");
  for (const std::string cmd : {"solve", "price", "learn --iterations 5", "report"}) {
    const CliResult r = run_smg(cmd + " " + scen + " --out " + quote(dir / "proj"));
    EXPECT_EQ(r.exit_code, 1) << cmd << r.err;
    EXPECT_NE(r.err.find("proj: holds what smg did not write (notes.txt, scen.toml)"), std::string::npos)
        << cmd << r.err;
    EXPECT_EQ(r.out, "") << cmd;
    EXPECT_EQ(read_text(dir / "proj" / "notes.txt"), "my notes") << cmd;
    EXPECT_EQ(entries(dir / "proj"), 2u) << cmd;
    EXPECT_EQ(entries(dir.path()), 1u) << cmd << ": a temporary directory is left";
  }
  // --out "$PWD" and --out . from inside the folder.
  for (const std::string out : {"\"$PWD\"", "."}) {
    const CliResult r =
        run_command("cd " + quote(dir / "proj") + " && '" + SMG_BINARY + "' solve scen.toml --out " + out);
    EXPECT_EQ(r.exit_code, 1) << out << r.err;
    EXPECT_NE(r.err.find("is the current directory"), std::string::npos) << out << r.err;
    EXPECT_EQ(entries(dir / "proj"), 2u) << out;
  }
  // The scenario put into smg's earlier output folder is not smg's to remove either.
  ASSERT_EQ(run_smg("solve " + scen + " --out " + quote(dir / "out")).exit_code, 0);
  fs::copy_file(dir / "proj" / "scen.toml", dir / "out" / "scen.toml");
  const CliResult r = run_smg("solve " + quote(dir / "out" / "scen.toml") + " --out " + quote(dir / "out"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("out: holds what smg did not write (scen.toml)"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "scen.toml"));
  // An empty folder made for the results is fine.
  fs::create_directories(dir / "empty");
  EXPECT_EQ(run_smg("solve " + scen + " --out " + quote(dir / "empty")).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir / "empty" / "summary.json"));
}

// SIGTERM (as SIGINT, SIGHUP and SIGQUIT) in the middle of a run: a message, exit 128 +
// signal, the earlier results as they were and no temporary directory (the report's is
// written from the start). Issue 25.4: SIGHUP (a closed terminal or ssh session) and SIGQUIT
// ended the run silently and left the hidden temporary directory; so did every other signal
// whose default action ends a process: SIGPIPE, SIGALRM, SIGUSR1 (a batch system's warning
// before its time limit), SIGUSR2, SIGXCPU (`ulimit -t`) and SIGXFSZ (`ulimit -f`).
TEST(Interrupt, ATerminatedRunLeavesTheEarlierOutputAndNoTemporaryFiles) {
  const std::string scen = quote(source_path("scenarios/example3_3_users.toml"));
  for (const auto& [name, code] : {std::pair{"TERM", 143}, std::pair{"HUP", 129}, std::pair{"QUIT", 131},
                                   std::pair{"PIPE", 141}, std::pair{"ALRM", 142}, std::pair{"USR1", 138},
                                   std::pair{"USR2", 140}, std::pair{"XCPU", 152}, std::pair{"XFSZ", 153}}) {
    TempDir dir;
    ASSERT_EQ(run_smg("solve " + scen + " --out " + quote(dir / "r")).exit_code, 0);
    const std::string before = read_text(dir / "r" / "summary.json");
    const std::size_t files = entries(dir / "r");
    TempDir script;
    write_text(script / "run.sh", "'" + std::string(SMG_BINARY) + "' report " + scen + " --out " + quote(dir / "r") +
                                      " --learn-iterations 1000000 --quiet & pid=$!\nsleep 2\nkill -" + name +
                                      " $pid\nwait $pid\necho \"exit $?\"\n");
    const CliResult r = run_command("sh " + quote(script / "run.sh"));
    EXPECT_NE(r.out.find("exit " + std::to_string(code)), std::string::npos) << name << r.out << r.err;
    EXPECT_NE(r.err.find(std::string("smg: interrupted by SIG") + name + "; stopped, unfinished output removed"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(read_text(dir / "r" / "summary.json"), before) << name;
    EXPECT_EQ(entries(dir / "r"), files) << name;
    EXPECT_EQ(entries(dir.path()), 1u) << name << ": a temporary directory is left";
  }
}

// Issue 25.5: a policy learned for another scenario was evaluated without a word (only the
// shapes were compared; metadata.scenario_sha256 was ignored). Now a warning names both.
TEST(Evaluate, APolicyLearnedForAnotherScenarioIsNamedInAWarning) {
  TempDir dir;
  const std::string example = read_text(source_path("scenarios/example3_3_users.toml"));
  write_text(dir / "a.toml", example);
  ASSERT_EQ(run_smg("learn " + quote(dir / "a.toml") + " --iterations 5 --out " + quote(dir / "l")).exit_code, 0);
  const std::string policy = quote(dir / "l" / "policy.json");
  const CliResult same = run_smg("evaluate " + quote(dir / "a.toml") + " --policy " + policy);
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(same.err.find("warning"), std::string::npos) << same.err;
  // Same shapes, other prices.
  std::string other = example;
  other.replace(other.find("alpha = "), 8, "alpha = 1");
  write_text(dir / "b.toml", other);
  const CliResult r = run_smg("evaluate " + quote(dir / "b.toml") + " --policy " + policy);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("smg: warning: " + (dir / "l" / "policy.json").string() +
                       ": was learned for another scenario (metadata.scenario_sha256 "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("not " + (dir / "b.toml").string()), std::string::npos) << r.err;
  EXPECT_EQ(run_smg("evaluate " + quote(dir / "b.toml") + " --policy " + policy + " --quiet").err, "");
}

// Issue 25.3: Monte Carlo evaluation with --samples 10^12 started without a work estimate.
TEST(WorkGuard, MonteCarloSamplesBeyondTheWorkLimitAreRefusedBeforeStarting) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example3_3_users.toml"));
  ASSERT_EQ(run_smg("learn " + example + " --iterations 5 --out " + quote(dir / "l")).exit_code, 0);
  const std::string policy = " --policy " + quote(dir / "l" / "policy.json");
  const CliResult r = run_smg("evaluate " + example + policy + " --method montecarlo --samples 1000000000000");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--samples: value 1000000000000 paths × 3 stages × 3 classes need about 9e+12 steps, more "
                       "than the limit of 1e+11"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(run_smg("evaluate " + example + policy + " --method montecarlo --samples 1000").exit_code, 0);
}

// Issue 25.3: `smg learn --iterations 300000000` on 3 users records a checkpoint every iteration
// (the tree is small): refused before the first iteration, as bad usage naming the two flags
// that change it, with nothing written and no memory used (here under a 10 GB budget).
TEST(MemoryBudget, CheckpointsOfTooManyLearningIterationsAreRefusedBeforeTheRun) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example3_3_users.toml"));
  const CliResult r = run_command("SMG_MEMORY_LIMIT_MB=10000 '" + std::string(SMG_BINARY) + "' learn " + example +
                                  " --iterations 300000000 --out " + quote(dir / "l"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("smg: error: --iterations: FP + MDP on 3 users in 3 classes (1107 action probabilities, "
                        "300000001 checkpoints of 9 tracked states) would take about ",
                        0),
            0u)
      << r.err;
  EXPECT_NE(r.err.find("more than the 10.5 GB available (SMG_MEMORY_LIMIT_MB = 10000); reduce --iterations, or record "
                       "fewer checkpoints (--checkpoint-every k > 1, or 0 for log-spaced)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "l"));
}

// Issue 25.3: a long horizon's stage games (their outcomes and coefficients, about 150 bytes
// each whatever the users) are in the estimate before the solve: 20,000 stages × 7 levels of 5
// users are refused under a 14 MB budget, naming the forecast (the file's parse, 89 KB × 106,
// fits), and solved under 200 MB, where summary.json (streamed) takes nothing more.
TEST(MemoryBudget, ALongHorizonIsBudgetedBeforeTheSolve) {
  TempDir dir;
  std::string forecast;
  for (int t = 0; t < 20000; ++t) forecast += (t ? ", " : "") + std::to_string(50 + (37 * t) % 90);
  std::string uniform7;
  for (int l = 0; l < 7; ++l)
    uniform7 += std::string(l ? ", " : "") + "[\"1/7\", \"1/7\", \"1/7\", \"1/7\", \"1/7\", \"1/7\", \"1/7\"]";
  const std::string file = dir / "long.toml";
  write_text(file, "[renewables]\nforecast = [" + forecast +
                       "]\nlevels = [30, 20, 10, 0, -10, -20, -30]\ntransition = [" + uniform7 +
                       "]\n"
                       "[pricing]\nalpha = 19\nbeta = 20\ngamma1 = 1\ngamma2 = 1\n"
                       "[[users]]\ntheta = [1.019, 1.01, 1.021, 1.025, 1.002]\ndmax = 4\n");
  const std::string smg = "'" + std::string(SMG_BINARY) + "' solve " + quote(file) + " --out ";
  const CliResult refused = run_command("SMG_MEMORY_LIMIT_MB=14 " + smg + quote(dir / "a"));
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_NE(refused.err.find("renewables.forecast: 5 users over 140000 stage games (20000 stages × 7 levels), with the "
                             "parsed scenario file (about 0.0"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("(SMG_MEMORY_LIMIT_MB = 14); use fewer stages (renewables.forecast)"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(dir / "a"));
  const CliResult solved = run_command("SMG_MEMORY_LIMIT_MB=200 " + smg + quote(dir / "b"));
  ASSERT_EQ(solved.exit_code, 0) << solved.err;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir / "b" / "summary.json"))["stages"].size(), 140000u);
}

// Issue 25.3: the scenario file's parse is in the budget before the file is read. A sparse
// 60 MB file (under the 64 MB limit of a scenario file; its NULs would be refused later, as a
// line longer than 16 MB) is refused from its size alone under a 100 MB budget: the file, its
// size, the estimate (its text and 105 bytes per byte, toml++'s document at its densest) and the
// limit are named; nothing is written. The CSV of `smg chain estimate` the same way.
TEST(MemoryBudget, AScenarioFileIsRefusedBeforeItsParse) {
  TempDir dir;
  const std::string file = dir / "sparse.toml";
  write_text(file, "");
  fs::resize_file(file, 60u << 20);
  const CliResult r = run_command("SMG_MEMORY_LIMIT_MB=100 '" + std::string(SMG_BINARY) + "' solve " + quote(file) +
                                  " --out " + quote(dir / "out"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err, fmt::format("smg: error: {}: the scenario file of 62914560 bytes would take about 6.67 GB of memory "
                               "to parse (its text and about 105 bytes per byte), more than the 0.105 GB available "
                               "(SMG_MEMORY_LIMIT_MB = 100); use a smaller scenario (fewer stages in "
                               "renewables.forecast, fewer values) or a larger memory limit\n",
                               file));
  EXPECT_FALSE(fs::exists(dir / "out"));
  // Under the default budget the same file is read, and refused for its content.
  const CliResult read = run_smg("solve " + quote(file));
  EXPECT_EQ(read.exit_code, 1) << read.err;
  EXPECT_NE(read.err.find("characters long, more than the limit of 16777216 for a scenario file"), std::string::npos)
      << read.err;

  const std::string csv = dir / "sparse.csv";
  write_text(csv, "");
  fs::resize_file(csv, 60u << 20);
  const CliResult chain =
      run_command("SMG_MEMORY_LIMIT_MB=100 '" + std::string(SMG_BINARY) + "' chain estimate --csv " + quote(csv) +
                  " --time-column t --value-column v --layout day-hours");
  EXPECT_EQ(chain.exit_code, 1) << chain.err;
  EXPECT_NE(
      chain.err.find(fmt::format("{}: the CSV file of 62914560 bytes would take about 0.252 GB of memory to parse "
                                 "(its text and about 3 bytes per byte), more than the 0.105 GB available "
                                 "(SMG_MEMORY_LIMIT_MB = 100)",
                                 csv)),
      std::string::npos)
      << chain.err;
}

TEST(Progress, IsShownOffATerminalOnlyWhenAskedFor) {
  const std::string example = quote(source_path("scenarios/example3_3_users.toml"));
  const CliResult quiet = run_smg("learn " + example + " --iterations 20");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
  const CliResult asked = run_smg("learn " + example + " --iterations 20 --progress");
  ASSERT_EQ(asked.exit_code, 0) << asked.err;
  EXPECT_NE(asked.err.find("FP+MDP iteration 20/20"), std::string::npos) << asked.err;
  EXPECT_EQ(asked.out, quiet.out);
}

// Work that would run for hours is refused before it starts, with the estimate and the limit;
// wide demand ranges no longer are such work (the maximiser's cost does not grow with them).
TEST(WorkGuard, HugeGridsAreRefusedBeforeStartingHugeDemandRangesSolved) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  const CliResult grid =
      run_smg("price " + example + " --alpha 1:30:10000 --beta 1:30:10000 --out " + quote(dir / "out"));
  EXPECT_EQ(grid.exit_code, 2) << grid.err;  // the flags chose the grid: bad usage naming them
  EXPECT_EQ(grid.err.rfind("smg: error: --alpha: 10000 × 10000 = 100000000 grid points need about", 0), 0u) << grid.err;
  EXPECT_NE(grid.err.find("more than the limit of 1e+11"), std::string::npos) << grid.err;
  write_text(dir / "wide.toml", kChain + "[[users]]\ncount = 50\ntheta = 1e3\ndmax = 536_870_911\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  // 50 users with D = {0..536870911} each (2.7·10^10 units): solved, with its certificate.
  const CliResult wide = run_smg("solve " + quote(dir / "wide.toml") + " --format json --out " + quote(dir / "out"));
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  const auto doc = nlohmann::json::parse(wide.out);
  EXPECT_EQ(doc["ne_gap"], 0.0);
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
}

// Under a 1 GB address-space limit (ulimit -v), inputs that need more are refused with
// the numbers and the limit, exit 1, nothing written. Not in the sanitizer build (ASan
// cannot start under ulimit -v; scripts/test.sh excludes MemoryLimitCli there).
void expect_refused_under_ulimit(const std::string& args, const std::string& message) {
  TempDir dir;
  const CliResult r =
      run_command("ulimit -v 1000000; '" + std::string(SMG_BINARY) + "' " + args + " --out " + quote(dir / "out"));
  EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  EXPECT_NE(r.err.find("(ulimit -v)"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_EQ(entries(dir.path()), 0u) << "a temporary file is left";
}

TEST(MemoryLimitCli, SolvePriceAndLearnRefuseWhatDoesNotFit) {
  TempDir dir;
  const std::string many = dir / "many.toml";
  write_text(many, kChain +
                       "[pricing.grid]\nalpha = [100, 200]\nbeta = [60]\n[[users]]\ncount = 40_000_000\n"
                       "theta = { distribution = \"uniform\", low = 0.5, high = 1.5, seed = 3 }\ndmax = 4\n");
  const std::string need = "users: 40000000 users over 9 stage games, with the parsed scenario file (about";
  expect_refused_under_ulimit("solve " + quote(many), need);
  expect_refused_under_ulimit("price " + quote(many), need);
  // One user whose policy has 2.7·10^8 action probabilities (2.2 GB).
  std::string forecast;
  for (int t = 0; t < 20; ++t) forecast += (t ? ", " : "") + std::string("10");
  const std::string storage = dir / "storage.toml";
  write_text(storage, "[renewables]\nforecast = [" + forecast +
                          "]\nlevels = [2, 1, 0, -1, -2]\n[renewables.transition]\n" +
                          "[pricing]\nalpha = 1\nbeta = 1\ngamma1 = 1\ngamma2 = 1\n"
                          "[[users]]\ntheta = 1\ndmax = 50\nbmax = 300\n");
  std::string text = read_text(storage);
  text.replace(text.find("[renewables.transition]\n"), 24,
               "transition = [[0.2, 0.2, 0.2, 0.2, 0.2], [0.2, 0.2, 0.2, 0.2, 0.2], [0.2, 0.2, 0.2, 0.2, 0.2], "
               "[0.2, 0.2, 0.2, 0.2, 0.2], [0.2, 0.2, 0.2, 0.2, 0.2]]\n");
  write_text(storage, text);
  expect_refused_under_ulimit("learn " + quote(storage) + " --iterations 10", "users: FP + MDP on 1 users");
}

// Issue 25, class 5: a flag given an empty value in any form is a usage error, and a value that
// is another flag (`--out $UNSET --quiet`: the shell drops the empty word) is refused rather
// than taken as the folder; nothing is written.
TEST(EmptyValues, AreUsageErrorsInEveryFormAndWriteNothing) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  const std::string example3 = quote(source_path("scenarios/example3_3_users.toml"));
  const std::string smg = "cd " + quote(dir.path()) + " && '" + std::string(SMG_BINARY) + "' ";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"solve " + example + " --out= --quiet", "--out: the value is empty"},
           {"solve " + example + " --out --quiet", "--out: the value is the flag --quiet"},
           {"price " + example + " --alpha= --beta 20", "--alpha: the value is empty"},
           {"learn " + example3 + " --out --verbose", "--out: the value is the flag --verbose"},
           {"report " + example + " --out --quiet", "--out: the value is the flag --quiet"},
           {"solve ''", "FILE: the value is empty"},
           {"evaluate " + example3 + " --policy ''", "--policy: the value is empty"},
           {"solve " + example + " --tolerance= --solver fip", "--tolerance: the value is empty"}}) {
    const CliResult r = run_command(smg + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("smg: error: " + message, 0), 0u) << args << "\n" << r.err;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(entries(dir.path()), 0u) << args << ": something was written";
  }
}

// Class 6: every numeric flag reads decimal numbers only (one parser for flags and lists):
// hexadecimal and padded numbers are refused with the flag, a subnormal is a number.
TEST(NumericFlags, AreDecimalWithSubnormalsKept) {
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"solve " + example + " --solver fip --tolerance 0x13",
            "--tolerance: \"0x13\" is not a decimal number (hexadecimal is not read)"},
           {"solve " + example + " --solver fip --tolerance ' 1'", "--tolerance: \" 1\" is not a number"},
           {"solve " + example + " --solver fip --tolerance 1e999", "--tolerance: \"1e999\" is beyond the range"},
           {"price " + example + " --alpha 0x13", "--alpha: \"0x13\" is not a decimal number"},
           {"price " + example + " --alpha 19 --beta 20:0x1p4:3", "--beta: \"0x1p4\" is not a decimal number"}}) {
    const CliResult r = run_smg(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("smg: error: " + message, 0), 0u) << args << "\n" << r.err;
  }
  const CliResult tiny = run_smg("solve " + example + " --solver fip --tolerance 5e-324 --format json");
  ASSERT_EQ(tiny.exit_code, 0) << tiny.err;
  EXPECT_EQ(nlohmann::json::parse(tiny.out)["ne_gap"], 0.0);
}

// Class 6: a value the user typed as a flag and the library refuses is a usage error naming
// the flag (exit 2); the same value from the scenario names its key and file (exit 1).
TEST(FlagValues, TheLibrarysRefusalNamesTheFlagNotTheScenarioKey) {
  TempDir dir;
  // 100000 users: FIP's per-user trace (--out) takes 1.6 MB an iteration, so a 20 MB budget
  // holds its first chunk (10 iterations) but not the next: refused mid-run.
  write_text(dir / "many.toml", kChain + "[[users]]\ncount = 100000\ntheta = 1\ndmax = 4\n");
  const std::string limited = "SMG_MEMORY_LIMIT_MB=20 '" + std::string(SMG_BINARY) + "' ";
  const CliResult flag = run_command(limited + "solve " + quote(dir / "many.toml") +
                                     " --solver fip --max-iterations 9000000000000000000 --out " + quote(dir / "out"));
  EXPECT_EQ(flag.exit_code, 2) << flag.err;
  EXPECT_EQ(flag.err.rfind("smg: error: --max-iterations: FIP's trace, grown to 20 of up to 9000000000000000000 "
                           "iterations on 100000 users",
                           0),
            0u)
      << flag.err;
  EXPECT_NE(flag.err.find("lower --max-iterations"), std::string::npos) << flag.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  write_text(dir / "fip.toml", kChain + "[solver]\nmethod = \"fip\"\nmax_iterations = 9000000000000000000\n"
                                        "[[users]]\ncount = 100000\ntheta = 1\ndmax = 4\n");
  const CliResult key = run_command(limited + "solve " + quote(dir / "fip.toml") + " --out " + quote(dir / "out"));
  EXPECT_EQ(key.exit_code, 1) << key.err;
  EXPECT_NE(key.err.find("fip.toml: solver.max_iterations: FIP's trace, grown to 20 of up to"), std::string::npos)
      << key.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Class 3: FIP's trace is budgeted as it grows, chunk by chunk, not for K_max up front: a run
// allowed 9·10^18 iterations that converges early is solved and writes its trace; one that
// outgrows the budget is refused mid-run (above), and one whose first chunk does not fit
// before the run.
TEST(MemoryBudget, FipsTraceIsBudgetedAsItGrows) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  const CliResult fits = run_command("SMG_MEMORY_LIMIT_MB=100 '" + std::string(SMG_BINARY) + "' solve " + example +
                                     " --solver fip --max-iterations 9000000000000000000 --format json --out " +
                                     quote(dir / "out"));
  ASSERT_EQ(fits.exit_code, 0) << fits.err;
  EXPECT_EQ(nlohmann::json::parse(fits.out)["ne_gap"], 0.0);
  EXPECT_TRUE(fs::exists(dir / "out" / "fip_trace.csv"));
  // Under 10 MB even the first chunk (16 MiB) does not fit: refused before the first iteration.
  const CliResult first = run_command("SMG_MEMORY_LIMIT_MB=10 '" + std::string(SMG_BINARY) + "' solve " + example +
                                      " --solver fip --progress --out " + quote(dir / "o2"));
  EXPECT_EQ(first.exit_code, 1) << first.err;
  EXPECT_NE(first.err.find("solver.max_iterations: FIP's trace, grown to"), std::string::npos) << first.err;
  EXPECT_EQ(first.err.find("FIP iteration"), std::string::npos) << "an iteration was run:\n" << first.err;
  EXPECT_FALSE(fs::exists(dir / "o2"));
}

// Class 3: best-response dynamics of a general game (a two-tier price) keeps a record of every
// profile seen, to stop on a cycle; it grows with the trace and is in the same budget, chunk by
// chunk: 16 MiB of first chunk at 2·40 bytes of trace and 64 of record an iteration is 116508
// iterations (FIP's trace alone would be 209715), refused under 10 MB before the first move.
TEST(MemoryBudget, BestResponseDynamicsBudgetsItsRecordOfSeenProfiles) {
  const std::string two_tier = quote(source_path("tests/data/tariffs/two_tier_50_users.toml"));
  const CliResult r = run_command("SMG_MEMORY_LIMIT_MB=10 '" + std::string(SMG_BINARY) + "' solve " + two_tier +
                                  " --solver fip --max-iterations 9000000000000000000 --progress");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("smg: error: --max-iterations: best-response dynamics' trace and record of the profiles "
                        "seen, grown to 116508 of up to 9000000000000000000 iterations on 50 users,",
                        0),
            0u)
      << r.err;
  EXPECT_NE(
      r.err.find("would take about 0.0168 GB of memory, more than the 0.0105 GB available (SMG_MEMORY_LIMIT_MB = 10)"),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("lower --max-iterations"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("FIP iteration"), std::string::npos) << "an iteration was run:\n" << r.err;
  // With room for it the same run is solved.
  const CliResult fits = run_command("SMG_MEMORY_LIMIT_MB=100 '" + std::string(SMG_BINARY) + "' solve " + two_tier +
                                     " --solver fip --max-iterations 9000000000000000000 --quiet");
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
}

// Class 6: scenario-wide checks on a [[users]] group name the group and the line of its table.
TEST(ScenarioChecks, AGroupsLimitNamesItsKeyAndLine) {
  TempDir dir;
  const std::string text = kChain + "[[users]]\ncount = 2\ntheta = 1\ndmax = 4\n\n[[users]]\ntheta = 2\ndmax = 5\n"
                                    "bmax = 3\ncmax = 6\n";
  const std::size_t at = text.rfind("[[users]]");
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  write_text(dir / "cmax.toml", text);
  const CliResult solve = run_smg("solve " + quote(dir / "cmax.toml"));
  EXPECT_EQ(solve.exit_code, 1) << solve.err;
  EXPECT_EQ(solve.err.rfind(fmt::format("smg: error: {}:{}: users[1].cmax: user 3 has cmax = 6 < dmax + bmax",
                                        (dir / "cmax.toml").string(), line),
                            0),
            0u)
      << solve.err;
  // 3 stages × 3 levels × (3·10^8 + 1) storage levels: more states than a user may have.
  std::string big = text;
  big.replace(big.find("bmax = 3\ncmax = 6"), 17, "bmax = 300000000");
  write_text(dir / "big.toml", big);
  const CliResult learn = run_smg("learn " + quote(dir / "big.toml") + " --iterations 2");
  EXPECT_EQ(learn.exit_code, 1) << learn.err;
  EXPECT_EQ(learn.err.rfind(fmt::format("smg: error: {}:{}: users[1]: user 3 has 3 stages × 3 renewable levels",
                                        (dir / "big.toml").string(), line),
                            0),
            0u)
      << learn.err;
}

// Class 6: the same [[users]] group checks name the group and its line in every command that
// builds the storage game or lifts the demand game (they are made in one place, the storage
// game's constructor and require_demand_game(Scenario)), not only in solve and learn.
TEST(ScenarioChecks, EveryCommandNamesAGroupsLine) {
  TempDir dir;
  // Group users[1]: cmax < dmax + bmax (no lift to G2) and 3 · 3 · (3·10^8 + 1) states (no G1).
  const std::string text = kChain + "[[users]]\ncount = 2\ntheta = 1\ndmax = 4\n\n[[users]]\ntheta = 2\ndmax = 5\n"
                                    "bmax = 300000000\ncmax = 6\n";
  const std::size_t at = text.rfind("[[users]]");
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  write_text(dir / "both.toml", text);
  write_text(dir / "policy.json", "{}");
  const std::string file = quote(dir / "both.toml");
  const std::string place = fmt::format("smg: error: {}:{}: ", (dir / "both.toml").string(), line);
  const std::string states = "users[1]: user 3 has 3 stages × 3 renewable levels";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"solve " + file, "users[1].cmax: user 3 has cmax = 6 < dmax + bmax"},
           {"learn " + file + " --iterations 2", states},
           {"evaluate " + file + " --policy " + quote(dir / "policy.json"), states},
           {"price " + file + " --alpha 100,200 --beta 60", states},
           {"report " + file + " --out " + quote(dir / "report"), states}}) {
    const CliResult r = run_smg(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind(place + message, 0), 0u) << args << "\n" << r.err;
  }
  // search = exact refuses the scenario for G2 at the group's line, naming the check.
  const CliResult exact = run_smg("price " + file + " --alpha 100,200 --beta 60 --search exact");
  EXPECT_EQ(exact.exit_code, 1) << exact.err;
  EXPECT_EQ(exact.err.rfind(place + "search = exact applies to the demand game G2 only", 0), 0u) << exact.err;
  EXPECT_NE(exact.err.find("users[1].cmax: user 3 has cmax = 6 < dmax + bmax"), std::string::npos) << exact.err;
  EXPECT_FALSE(fs::exists(dir / "report"));
  // The lift's other group checks (a lossy battery that starts full, fractional own generation
  // with a battery) name the group's line and key too, not only the file.
  for (const auto& [keys, message] : std::vector<std::pair<std::string, std::string>>{
           {"initial_storage = 2\ncharge_efficiency = 0.9\n",
            "users[1].initial_storage: user 3 has a battery with losses, rate limits or costs and initial storage"},
           {"generation_share = 0.01\n", "users[1].generation_share: user 3 has a battery and own generation"}}) {
    const std::string battery = "bmax = 300000000\ncmax = 6\n";
    std::string group = text;
    group.replace(group.find(battery), battery.size(), "bmax = 2\ncmax = 20\n" + keys);
    write_text(dir / "lift.toml", group);
    const CliResult r = run_smg("solve " + quote(dir / "lift.toml"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err.rfind(fmt::format("smg: error: {}:{}: {}", (dir / "lift.toml").string(), line, message), 0), 0u)
        << r.err;
  }
}

// Class 3: a price grid whose results do not fit the memory budget is refused before its first
// point, naming the grid (here under a 0.3 GB budget: 7 million points of 48 bytes take about
// 0.336 GB; price.json and the table are streamed and take nothing per point). Class 6: a grid
// of flags is bad usage naming them (it was exit 1 naming pricing.grid, the key they override);
// a grid of the file names the file.
TEST(MemoryBudget, AHugePriceGridIsRefusedBeforeItsFirstPoint) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  const std::string limited = "SMG_MEMORY_LIMIT_MB=300 '" + std::string(SMG_BINARY) + "' price ";
  const CliResult r =
      run_command(limited + example + " --alpha 1:30:7000 --beta 1:30:1000 --progress --out " + quote(dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("smg: error: --alpha: the results of 7000 × 1000 = 7000000 grid points would take about "
                       "0.336 GB"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("use fewer grid points"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("pricing grid point 1/"), std::string::npos) << "a point was solved:\n" << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // The same grid from the scenario's [pricing.grid] (whose α and β lines it replaces).
  std::string text = read_text(source_path("scenarios/example2_50_users.toml"));
  std::string alpha, beta;
  for (int k = 0; k < 7000; ++k) alpha += fmt::format("{}{}", k ? ", " : "", 1 + k * 29.0 / 6999);
  for (int k = 0; k < 1000; ++k) beta += fmt::format("{}{}", k ? ", " : "", 1 + k * 29.0 / 999);
  text.replace(text.find("alpha = [19, 20, 21]\nbeta = [19, 20, 21]"), 40,
               "alpha = [" + alpha + "]\nbeta = [" + beta + "]");
  write_text(dir / "grid.toml", text);
  const CliResult file = run_command(limited + quote(dir / "grid.toml") + " --out " + quote(dir / "out"));
  EXPECT_EQ(file.exit_code, 1) << file.err;
  EXPECT_EQ(
      file.err.rfind(
          fmt::format("smg: error: {}: pricing.grid: the results of 7000 × 1000", (dir / "grid.toml").string()), 0),
      0u)
      << file.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Class 6: prices a flag chose (the grid's --alpha and --beta, the exact box's and the
// refinement's bounds) whose payoffs leave the range smg computes in are refused before any
// solving as bad usage naming that flag; they were refused when first solved, mid-search, as
// the key they override (pricing.alpha), exit 1. The file's own price stays the file's.
TEST(FlagValues, PricesBeyondThePayoffRangeNameTheFlagBeforeAnySolving) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  const std::string payment = ": the payment P·d at the largest demand (D = 200, d = 4, P = ";
  for (const auto& [args, flag] : std::vector<std::pair<std::string, std::string>>{
           {"--alpha 1e300 --beta 20", "--alpha"},
           {"--alpha 20 --beta 15,1e300", "--beta"},
           {"--search exact --alpha 15:1e300:3 --beta 15:25:3", "--alpha"},
           {"--search exact --exact-alpha-bounds 1:1e300 --exact-beta-bounds 1:2", "--exact-alpha-bounds"},
           {"--alpha 15,20 --beta 20 --refine sbplx --refine-alpha-bounds 1:1e300 --refine-beta-bounds 1:30",
            "--refine-alpha-bounds"}}) {
    const CliResult r = run_smg("price " + example + " " + args + " --progress --out " + quote(dir / "out"));
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("smg: error: " + flag + payment, 0), 0u) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("or give a smaller " + flag + "\n"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("grid point 1/"), std::string::npos) << "a point was solved:\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  std::string text = read_text(source_path("scenarios/example2_50_users.toml"));
  const std::size_t at = text.find("alpha = ");
  text.replace(at, text.find('\n', at) - at, "alpha = 1e300");
  write_text(dir / "s.toml", text);
  const CliResult file = run_smg("price " + quote(dir / "s.toml"));
  EXPECT_EQ(file.exit_code, 1) << file.err;
  EXPECT_NE(file.err.find("pricing.alpha" + payment), std::string::npos) << file.err;
}

// Class 6: smg report's learning refused for its iterations names the report's flag,
// --learn-iterations, and no flag the report does not have (--checkpoint-every).
TEST(FlagValues, TheReportsLearningIterationsAreNamedAsItsOwnFlag) {
  TempDir dir;
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example3_3_users.toml")) +
                              " --learn-iterations 9000000000000000000 --out " + quote(dir / "r"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("smg: error: --learn-iterations: FP + MDP on 3 users in 3 classes", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("; reduce --learn-iterations\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--checkpoint-every"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "r"));
}

// Class 5: what smg writes to stdout must arrive. `> result.json` on a full disk exited 0 with
// nothing written; now it is an error naming stdout. A closed pipe (`| head`) ends as SIGPIPE
// would (141), after --out is in place. A file beyond `ulimit -f` (SIGXFSZ, which ended the run
// silently and left the temporary directory) is an error naming the file where the user will
// find it, not its hidden temporary path, and nothing is left.
TEST(Stdout, AWriteThatFailsIsAnErrorNotSuccess) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  const std::string smg = "'" + std::string(SMG_BINARY) + "' ";
  for (const std::string& args :
       std::vector<std::string>{"solve " + example, "solve " + example + " --format json", "--help"}) {
    const CliResult r = run_command("{ " + smg + args + " > /dev/full; }");
    EXPECT_EQ(r.exit_code, 1) << args << r.err;
    EXPECT_EQ(r.err, "smg: error: stdout: writing failed (No space left on device); what it holds is incomplete\n")
        << args;
  }
  std::string forecast;
  for (int t = 0; t < 3000; ++t) forecast += (t ? ", " : "") + std::to_string(50 + (37 * t) % 90);
  write_text(dir / "long.toml", "[renewables]\nforecast = [" + forecast +
                                    "]\nlevels = [0]\ntransition = [[1]]\n[pricing]\nalpha = 19\nbeta = 20\n"
                                    "gamma1 = 1\ngamma2 = 1\n[[users]]\ntheta = 1\ndmax = 4\n");
  const CliResult pipe = run_command("{ " + smg + "solve " + quote(dir / "long.toml") + " --format json --out " +
                                     quote(dir / "p") + "; echo $? > " + quote(dir / "rc") + "; } | head -c 1");
  EXPECT_EQ(read_text(dir / "rc"), "141\n") << pipe.err;
  EXPECT_EQ(pipe.err, "");
  EXPECT_TRUE(fs::exists(dir / "p" / "summary.json"));
  const CliResult big = run_command("ulimit -f 8; " + smg + "solve " + example + " --out " + quote(dir / "f"));
  EXPECT_EQ(big.exit_code, 1) << big.err;
  EXPECT_EQ(big.err.rfind("smg: error: " + (dir / "f").string() + "/", 0), 0u) << big.err;
  EXPECT_NE(big.err.find(": writing failed (File too large)\n"), std::string::npos) << big.err;
  EXPECT_FALSE(fs::exists(dir / "f"));
  EXPECT_EQ(entries(dir.path()), 3u) << "a temporary directory is left";  // long.toml, rc and p
}

}  // namespace
}  // namespace smg::testing
