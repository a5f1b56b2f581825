// The bundled scenarios end to end through the CLI: the numbers a user reads.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace smg {
namespace {

using nlohmann::json;
using testing::run_smg;
using testing::source_path;
using testing::TempDir;

const std::string kExample1 = "'" + source_path("scenarios/example2_50_users.toml") + "'";

TEST(ExampleScenarios, Example1SolveIsAnEquilibriumAtEveryStageGame) {
  const testing::CliResult r = run_smg("solve " + kExample1 + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["solver"], "potential");
  EXPECT_EQ(doc["users"], 50);
  ASSERT_EQ(doc["stages"].size(), 21u);  // 7 stages × 3 levels
  const std::vector<double> forecast = {50, 110, 90, 130, 80, 70, 100};
  for (const json& s : doc["stages"]) {
    EXPECT_EQ(s["ne_gap"].get<double>(), 0.0);
    const int t = s["t"];
    const double e = s["e"], omega = s["omega"];
    EXPECT_EQ(e, forecast[t - 1] + omega);
    // Total = Σ per-user demands, price = α/(n e + γ1)·D + β/(e + γ2) with α = 19, β = 20.
    double total = 0;
    ASSERT_EQ(s["demands"].size(), 50u);
    for (const json& d : s["demands"]) {
      EXPECT_GE(d.get<int>(), 0);
      EXPECT_LE(d.get<int>(), 4);
      total += d.get<double>();
    }
    EXPECT_EQ(s["total_demand"].get<double>(), total);
    EXPECT_NEAR(s["price"].get<double>(), 19.0 / (50 * e + 1) * total + 20.0 / (e + 1), 1e-12);
    EXPECT_EQ(s["controllable"].get<double>(), total - e);
    if (t == 1) {
      EXPECT_NEAR(s["probability"].get<double>(), 1.0 / 3, 1e-15);
    }
  }
  EXPECT_EQ(doc["ne_gap"].get<double>(), 0.0);
  EXPECT_TRUE(doc["leader_payoff"].is_number());
  EXPECT_EQ(doc["values"].size(), 50u);
}

TEST(ExampleScenarios, Example1FipReachesAnEquilibriumWithTheSameTotalsWhereUnique) {
  const testing::CliResult fip = run_smg("solve " + kExample1 + " --solver fip --seed 5 --format json");
  ASSERT_EQ(fip.exit_code, 0) << fip.err;
  const json doc = json::parse(fip.out);
  EXPECT_EQ(doc["solver"], "fip");
  EXPECT_TRUE(doc["fip"]["converged"].get<bool>());
  for (const json& s : doc["stages"]) EXPECT_LE(s["ne_gap"].get<double>(), 1e-9);
  // The potential maximiser's expected potential bounds every equilibrium's.
  const json pot = json::parse(run_smg("solve " + kExample1 + " --format json").out);
  EXPECT_LE(doc["expected_potential"].get<double>(), pot["expected_potential"].get<double>() + 1e-9);
}

TEST(ExampleScenarios, Example4PriceReportsTheWholeGridAndItsBest) {
  TempDir dir;
  const testing::CliResult r = run_smg("price " + kExample1 + " --format json --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  ASSERT_EQ(doc["grid"].size(), 9u);
  double best = -1e300;
  for (const json& g : doc["grid"]) best = std::max(best, g["leader_payoff"].get<double>());
  EXPECT_EQ(doc["best"]["leader_payoff"].get<double>(), best);
  EXPECT_EQ(doc["best"]["ne_gap"].get<double>(), 0.0);
  // The grid point (19, 20) is the scenario's own pricing: same U as `smg solve`.
  const json solved = json::parse(run_smg("solve " + kExample1 + " --format json").out);
  for (const json& g : doc["grid"])
    if (g["alpha"] == 19 && g["beta"] == 20) {
      EXPECT_EQ(g["leader_payoff"], solved["leader_payoff"]);
    }
  EXPECT_TRUE(std::filesystem::exists(dir / "grid.csv"));
  EXPECT_EQ(json::parse(testing::read_text(dir / "price.json")), doc);
}

TEST(ExampleScenarios, SameInputSameBytes) {
  TempDir a, b;
  for (const std::string cmd : {"solve", "price"}) {
    const testing::CliResult r1 =
        run_smg(cmd + " " + kExample1 + " --solver fip --seed 9 --out '" + a.path().string() + "'");
    const testing::CliResult r2 =
        run_smg(cmd + " " + kExample1 + " --solver fip --seed 9 --out '" + b.path().string() + "'");
    ASSERT_EQ(r1.exit_code, 0) << r1.err;
    EXPECT_EQ(r1.out, r2.out) << cmd;
  }
  for (const auto& entry : std::filesystem::directory_iterator(a.path()))
    EXPECT_EQ(testing::read_text(entry.path()), testing::read_text(b / entry.path().filename().string()))
        << entry.path();
}

TEST(ExampleScenarios, OutDirectoryHoldsTheDocumentedFiles) {
  TempDir dir;
  const testing::CliResult r = run_smg("solve " + kExample1 + " --solver fip --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"summary.json", "stages.csv", "demands.csv", "demands.npy", "fip_trace.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
  const std::string demands = testing::read_text(dir / "demands.csv");
  EXPECT_EQ(std::count(demands.begin(), demands.end(), '\n'), 51);  // header + 50 users
  const std::string npy = testing::read_text(dir / "demands.npy");
  EXPECT_EQ(npy.substr(0, 6), "\x93NUMPY");
  EXPECT_NE(npy.find("'shape': (7, 3, 50)"), std::string::npos);
  EXPECT_EQ(npy.size() % 64, (21u * 50u) % 64);  // header padded to 64 bytes, then one byte per demand
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << "left over: " << entry.path();
}

}  // namespace
}  // namespace smg
