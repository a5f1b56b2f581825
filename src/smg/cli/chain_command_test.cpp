// smg chain estimate end to end: a hand-made CSV, the shipped PVDAQ file, bad inputs.
#include <filesystem>
#include <string>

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

}  // namespace
}  // namespace smg
