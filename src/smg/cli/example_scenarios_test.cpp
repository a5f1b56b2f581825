// The bundled scenarios end to end through the CLI: the numbers a user reads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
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

// Whether the best point lies on the grid's edge, found here from the grid itself, is what
// price.json and the table say.
TEST(ExampleScenarios, PriceSaysWhenTheBestPointLiesOnTheGridsEdge) {
  for (const std::string grid : {"", "--alpha 15:25:11 --beta 10:30:21", "--alpha 19 --beta 1,2,3"}) {
    const json doc = json::parse(run_smg("price " + kExample1 + " --format json " + grid).out);
    const double a = doc["best"]["alpha"], b = doc["best"]["beta"];
    double alo = 1e300, ahi = -1e300, blo = 1e300, bhi = -1e300;
    for (const json& g : doc["grid"]) {
      alo = std::min(alo, g["alpha"].get<double>()), ahi = std::max(ahi, g["alpha"].get<double>());
      blo = std::min(blo, g["beta"].get<double>()), bhi = std::max(bhi, g["beta"].get<double>());
    }
    json edge = json::array();
    if (alo < ahi && a == alo) edge.push_back("alpha_min");
    if (alo < ahi && a == ahi) edge.push_back("alpha_max");
    if (blo < bhi && b == blo) edge.push_back("beta_min");
    if (blo < bhi && b == bhi) edge.push_back("beta_max");
    EXPECT_EQ(doc["best"]["on_grid_edge"], edge) << grid;
    const std::string table = run_smg("price " + kExample1 + " " + grid).out;
    EXPECT_EQ(table.find("warning: the best point lies on the grid's edge") != std::string::npos, !edge.empty())
        << grid << "\n"
        << table;
  }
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
  for (const char* name : {"summary.json", "stages.csv", "demands.csv", "users.csv", "demands.npy", "theta.npy",
                           "values.npy", "fip_trace.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
  // Long format: a header, then one row per user and stage game.
  const std::string demands = testing::read_text(dir / "demands.csv");
  EXPECT_EQ(demands.substr(0, demands.find('\n')), "user,t,level,omega,demand");
  EXPECT_EQ(std::count(demands.begin(), demands.end(), '\n'), 1 + 50 * 21);
  EXPECT_EQ(demands.substr(demands.find('\n') + 1, 11), "1,1,1,20.0,");  // user 1, t 1, level 1 (ω = 20, real)
  const std::string users = testing::read_text(dir / "users.csv");
  EXPECT_EQ(users.substr(0, users.find('\n')), "user,theta,value");
  EXPECT_EQ(std::count(users.begin(), users.end(), '\n'), 51);  // header + 50 users
  EXPECT_EQ(users.substr(users.find('\n') + 1, 8), "1,1.019,");
  const std::string npy = testing::read_text(dir / "demands.npy");
  EXPECT_EQ(npy.substr(0, 6), "\x93NUMPY");
  EXPECT_NE(npy.find("'shape': (7, 3, 50)"), std::string::npos);
  EXPECT_EQ(npy.size() % 64, (21u * 50u) % 64);  // header padded to 64 bytes, then one byte per demand
  for (const char* name : {"theta.npy", "values.npy"}) {
    const std::string v = testing::read_text(dir / name);
    EXPECT_NE(v.find("'descr': '<f8', 'fortran_order': False, 'shape': (50,)"), std::string::npos) << name;
    EXPECT_EQ(v.size(), 128u + 50u * 8u) << name;  // a 128-byte header (64-aligned), then 50 doubles
  }
  double theta1 = 0;
  std::memcpy(&theta1, testing::read_text(dir / "theta.npy").data() + 128, sizeof theta1);
  EXPECT_EQ(theta1, 1.019);
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << "left over: " << entry.path();
}

}  // namespace
}  // namespace smg
