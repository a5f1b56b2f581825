// smg chain estimate end to end: a hand-made CSV, the shipped PVDAQ file, bad inputs.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"

namespace smg {
namespace {

using smg::testing::run_smg;
using smg::testing::TempDir;
using smg::testing::write_text;

const std::string kPvdaq = smg::testing::source_path("data/pvdaq/pvdaq_system50_ac_power.csv");
const std::string kPvdaqArgs = "--csv '" + kPvdaq + "' --time-column measured_on --value-column ac_power_2 ";

/// Hourly rows (−07:00), constant power P W on each day: daily energy 0.024·P kWh.
std::string hand_csv() {
  const std::pair<const char*, double> days[] = {{"2012-01-01", 500}, {"2012-01-02", 1000}, {"2012-01-03", 1500},
                                                 {"2012-02-01", 700}, {"2012-02-02", 1000}, {"2012-02-03", 1000},
                                                 {"2012-03-01", 300}, {"2012-03-02", 1300}, {"2012-03-03", 2000}};
  std::string out = "when,power\n";
  for (const auto& [date, w] : days)
    for (int h = 0; h < 24; ++h) out += fmt::format("{} {:02}:00:00-07:00,{}\n", date, h, w);
  return out;
}

TEST(ChainCommand, HandMadeCsvGivesTheHandComputedEstimate) {
  TempDir dir;
  write_text(dir / "hand.csv", hand_csv());
  const auto r =
      run_smg(fmt::format("chain estimate --csv '{}' --time-column when --value-column power --layout month-days "
                          "--days 3 --levels=5,0,-5 --format json",
                          (dir / "hand.csv").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // ζ = [12, 24, 36], [16.8, 24, 24], [7.2, 31.2, 48]: ê = [12, 26.4, 36]; levels as in
  // chain_estimation_test: pairs 0→0 ×2, +5→0, 0→−5, −5→+5, +5→+5.
  ASSERT_EQ(j["forecast"].size(), 3u);
  EXPECT_NEAR(j["forecast"][0].get<double>(), 12, 1e-9);
  EXPECT_NEAR(j["forecast"][1].get<double>(), 26.4, 1e-9);
  EXPECT_NEAR(j["forecast"][2].get<double>(), 36, 1e-9);
  EXPECT_EQ(j["levels"], nlohmann::json::parse("[5.0, 0.0, -5.0]"));
  EXPECT_EQ(j["counts"], nlohmann::json::parse("[[1,1,0],[0,2,1],[1,0,0]]"));
  EXPECT_NEAR(j["transition"][1][1].get<double>(), 2.0 / 3, 1e-15);
  EXPECT_EQ(j["transition"][2][0].get<double>(), 1.0);
  EXPECT_EQ(j["replicates"].size(), 3u);
  EXPECT_EQ(j["replicates"][1]["label"], "2012-02");
  EXPECT_TRUE(j["skipped"].empty());
  EXPECT_EQ(j["series"]["rows"], 9 * 24);
}

TEST(ChainCommand, TomlOutputPastesIntoAScenarioThatSolves) {
  TempDir dir;
  const auto r =
      run_smg("chain estimate " + kPvdaqArgs +
              "--layout month-days --from 2012-01-01 --to 2012-06-30 --scale 6 --levels=20,0,-20 --format toml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(
      run_smg("chain estimate " + kPvdaqArgs +
              "--layout month-days --from 2012-01-01 --to 2012-06-30 --scale 6 --levels=20,0,-20 --format json")
          .out);
  const std::string scenario = r.out +
                               "\n[pricing]\nalpha = 19\nbeta = 20\ngamma1 = 1\ngamma2 = 1\n\n"
                               "[[users]]\ndmax = 4\ntheta = [1.0, 1.1, 1.2, 1.3, 1.4]\n";
  write_text(dir / "s.toml", scenario);
  const Scenario s = load_scenario(dir / "s.toml");
  ASSERT_EQ(s.chain.stages(), 7);
  ASSERT_EQ(s.chain.levels(), 3);
  for (int t = 0; t < 7; ++t) EXPECT_NEAR(s.chain.forecast(t), j["forecast"][t].get<double>(), 1e-12);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s.chain.level(a), j["levels"][a].get<double>());
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(s.chain.transition(0, a, b), j["transition"][a][b].get<double>(), 1e-15);
  }
  EXPECT_EQ(run_smg("solve '" + (dir / "s.toml").string() + "'").exit_code, 0);
}

TEST(ChainCommand, ShippedFileTableAndPerStageJson) {
  const auto table = run_smg("chain estimate " + kPvdaqArgs + "--layout month-days");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("63169 rows, 2279 blank, 27876 negative clipped to 0"), std::string::npos) << table.out;
  const auto r =
      run_smg("chain estimate " + kPvdaqArgs +
              "--layout day-hours --from 2012-01-01 --to 2012-06-30 --days 7 --per-stage --initial empirical "
              "--empty-rows stay --nonnegative --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["replicates"].size(), 42u);
  ASSERT_EQ(j["transition"].size(), 23u);
  for (const auto& q : j["transition"])
    for (const auto& row : q) {
      double sum = 0;
      for (const auto& p : row) sum += p.get<double>();
      EXPECT_NEAR(sum, 1, 1e-12);
    }
}

TEST(ChainCommand, BundledScenariosFromTheDataRun) {
  for (const char* name : {"scenarios/pvdaq_daily_50_users.toml"}) {
    const std::string file = "'" + smg::testing::source_path(name) + "'";
    EXPECT_EQ(run_smg("solve " + file).exit_code, 0) << name;
    EXPECT_EQ(run_smg("price " + file).exit_code, 0) << name;
  }
  // The 1M-user scenario is run by hand and in docs/renewable-chain.md (a few seconds);
  // here only its file is checked to load.
  const Scenario hourly = load_scenario(smg::testing::source_path("scenarios/pvdaq_hourly_1m_users.toml"));
  EXPECT_EQ(hourly.chain.stages(), 24);
  EXPECT_EQ(hourly.users_count(), 1000000u);
}

struct BadCase {
  std::string name, args, message;
};

TEST(ChainCommand, BadInputsFailClearlyAndWriteNothing) {
  TempDir dir;
  const std::string head = "measured_on,ac_power_2\n";
  write_text(dir / "bad_time.csv", head + "2012-01-01 00:00:00-07:00,1\n2012-13-01 00:15:00-07:00,1\n");
  write_text(dir / "unsorted.csv", head + "2012-01-01 00:15:00-07:00,1\n2012-01-01 00:00:00-07:00,1\n");
  write_text(dir / "duplicate.csv", head + "2012-01-01 00:00:00-07:00,1\n2012-01-01 00:00:00-07:00,2\n");
  const std::string cols = " --time-column measured_on --value-column ac_power_2 --layout month-days";
  auto csv = [&](const char* f) { return "--csv '" + (dir / f).string() + "'" + cols; };
  const BadCase cases[] = {
      {"missing file", "--csv '" + (dir / "none.csv").string() + "'" + cols, "none.csv: cannot open the CSV file"},
      {"missing column", "--csv '" + kPvdaq + "' --time-column time --value-column ac_power_2 --layout month-days",
       "pvdaq_system50_ac_power.csv:1: no column named \"time\""},
      {"bad timestamp", csv("bad_time.csv"), "bad_time.csv:3: timestamp \"2012-13-01 00:15:00-07:00\" is not ISO-8601"},
      {"unsorted", csv("unsorted.csv"),
       "unsorted.csv:3: timestamp \"2012-01-01 00:00:00-07:00\" is earlier than the one on line 2"},
      {"duplicate", csv("duplicate.csv"),
       "duplicate.csv:3: timestamp \"2012-01-01 00:00:00-07:00\" repeats the one on line 2"},
      {"empty range", "chain-range", "no data in the date range 2015-01-01..2015-06-30"},
      {"empty row", "chain-empty-row", "has no observations at step 1 → 2"},
      {"bad date", "chain-bad-date", "--from: \"2012-02-30\" is not a date"},
      {"bad smoothing", "chain-smoothing", "--smoothing: value -1 is not allowed"},
  };
  for (const BadCase& c : cases) {
    std::string args = c.args;
    if (args == "chain-range") args = "--csv '" + kPvdaq + "'" + cols + " --from 2015-01-01 --to 2015-06-30";
    if (args == "chain-empty-row")
      args = "--csv '" + kPvdaq + "'" + cols + " --from 2012-01-01 --to 2012-06-30 --levels=20,0,-20 --per-stage";
    if (args == "chain-bad-date") args = "--csv '" + kPvdaq + "'" + cols + " --from 2012-02-30";
    if (args == "chain-smoothing") args = "--csv '" + kPvdaq + "'" + cols + " --smoothing -1";
    const auto out = dir / "out.toml";
    const auto r = run_smg("chain estimate " + args + " --format toml --out '" + out.string() + "'");
    // A flag value out of range is bad usage (2), a file that does not give a chain bad input (1).
    const bool usage = c.name == "bad date" || c.name == "bad smoothing";
    EXPECT_EQ(r.exit_code, usage ? 2 : 1) << c.name;
    EXPECT_TRUE(r.out.empty()) << c.name;
    EXPECT_NE(r.err.find("smg: error: "), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
}

// Issue 25.1: `--csv pv.csv --out pv.csv` replaced the user's measured data by the estimate
// (exit 0); an --out that is a folder failed only after the estimate. Both are refused before
// it as bad usage, the CSV and the folder as they were.
TEST(ChainCommand, AnOutThatIsTheCsvOrAFolderIsRefusedBeforeTheEstimate) {
  TempDir dir;
  std::filesystem::copy_file(kPvdaq, dir / "pv.csv");
  std::filesystem::create_directories(dir / "proj");
  const std::string csv = "--csv '" + (dir / "pv.csv").string() +
                          "' --time-column measured_on --value-column ac_power_2 --layout month-days --format toml ";
  for (const auto& [out, message] : std::vector<std::pair<std::string, std::string>>{
           {(dir / "pv.csv").string(), fmt::format("smg: error: --out: {}: is the input file {}; writing the output "
                                                   "there would replace it: give another file",
                                                   (dir / "pv.csv").string(), (dir / "pv.csv").string())},
           {(dir / "proj" / ".." / "pv.csv").string(), "is the input file"},
           {(dir / "proj").string(), fmt::format("smg: error: --out: {}: is a directory; the output is one file: give "
                                                 "its name, e.g. {}",
                                                 (dir / "proj").string(), (dir / "proj" / "chain.toml").string())}}) {
    const auto r = run_smg("chain estimate " + csv + "--out '" + out + "'");
    EXPECT_EQ(r.exit_code, 2) << out << r.err;
    EXPECT_EQ(r.err.rfind("smg: error: --out: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  EXPECT_EQ(smg::testing::read_text(dir / "pv.csv"), smg::testing::read_text(kPvdaq));
  EXPECT_TRUE(std::filesystem::is_empty(dir / "proj"));
  // Another file is written (and replaced, as an output file is).
  write_text(dir / "chain.toml", "old");
  ASSERT_EQ(run_smg("chain estimate " + csv + "--out '" + (dir / "chain.toml").string() + "'").exit_code, 0);
  EXPECT_EQ(smg::testing::read_text(dir / "chain.toml").rfind("# Estimated by smg chain estimate", 0), 0u);
}

// Issue 25.6: the levels are a setting, so what is wrong with them is bad usage naming --levels
// (it was exit 1 naming the key levels[1]); a chain that reaches e = ê + ω < 0 (a night stage of
// ê = 0 under day-hours) advised "a larger --scale", which never changes the sign of automatic
// levels: the advice is now what keeps every reachable e ≥ 0, and a larger scale only for
// levels given as numbers (which do not scale).
TEST(ChainCommand, LevelsAreNamedAsTheFlagAndANegativeEnergyGetsTheFixThatWorks) {
  const std::string months = "chain estimate " + kPvdaqArgs + "--layout month-days ";
  for (const auto& [levels, message] : std::vector<std::pair<std::string, std::string>>{
           {"1,1,0", "smg: error: --levels: level 1 is listed twice (values 1 and 2), levels must be distinct"},
           {"0,1,2,1", "smg: error: --levels: level 1 is listed twice (values 2 and 4)"}}) {
    const auto r = run_smg(months + "--levels " + levels);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind(message, 0), 0u) << r.err;
  }
  std::string many;
  for (int k = 0; k < 1001; ++k) many += (k ? "," : "") + std::to_string(k);
  const auto too_many = run_smg(months + "--levels " + many);
  EXPECT_EQ(too_many.exit_code, 2) << too_many.err;
  EXPECT_EQ(too_many.err.rfind("smg: error: --levels: has 1001 levels, more than the limit of 1000", 0), 0u)
      << too_many.err;

  const std::string hours = "chain estimate " + kPvdaqArgs + "--layout day-hours --from 2012-06-01 --to 2012-06-30 ";
  const auto automatic = run_smg(hours);
  EXPECT_EQ(automatic.exit_code, 1) << automatic.err;
  EXPECT_NE(automatic.err.find("< 0, reachable with probability"), std::string::npos) << automatic.err;
  EXPECT_NE(
      automatic.err.find("; give --nonnegative, --per-stage, --empty-rows stay, --initial empirical (each stage "
                         "then reaches only the levels observed there, all keeping ê + ω ≥ 0), or other levels\n"),
      std::string::npos)
      << automatic.err;
  EXPECT_EQ(automatic.err.find("scale"), std::string::npos) << automatic.err;
  const auto some = run_smg(hours + "--nonnegative --per-stage --smoothing 0.5");
  EXPECT_EQ(some.exit_code, 1) << some.err;
  EXPECT_NE(some.err.find("; give --empty-rows stay, --initial empirical, no --smoothing (each stage"),
            std::string::npos)
      << some.err;
  const auto given = run_smg(hours + "--levels 1,0,-1");
  EXPECT_EQ(given.exit_code, 1) << given.err;
  EXPECT_NE(given.err.find("or other levels, or a larger --scale (the levels given do not scale with it)\n"),
            std::string::npos)
      << given.err;
  // The advice works: the same data and levels give a valid chain.
  const auto fixed = run_smg(hours + "--nonnegative --per-stage --empty-rows stay --initial empirical --format toml");
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_NE(fixed.out.find("[renewables]"), std::string::npos);
}

}  // namespace
}  // namespace smg
