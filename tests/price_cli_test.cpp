// smg price on the storage game G1 (FP + MDP per grid point) and its refinement, through
// the binary: the documents, the grid-edge notice, bad inputs.
#include <gtest/gtest.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace smg::testing {
namespace {

using nlohmann::json;

// The study's Example 5 (2 users who store, nonlinear utility) with leader costs and a 3 × 3 grid.
std::string example5_with_leader(const TempDir& dir) {
  const std::string text = read_text(source_path("scenarios/example5_2_users.toml")) +
                           "\n[pricing.grid]\nalpha = { from = 0.5, to = 1.5, count = 3 }\n"
                           "beta = { from = 1, to = 2, count = 3 }\n"
                           "[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 1\n";
  write_text(dir / "example5.toml", text);
  return "'" + (dir / "example5.toml").string() + "'";
}

TEST(PriceCli, StorageGameEveryPointReportsUNashConvAndIterations) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const CliResult r = run_smg("price " + file + " --format json --quiet --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(json::parse(read_text(dir / "out/price.json")), doc);
  ASSERT_EQ(doc["grid"].size(), 9u);
  double best = -1e300;
  for (const json& p : doc["grid"]) {
    EXPECT_TRUE(p["exact"].get<bool>());
    EXPECT_TRUE(p["leader_standard_error"].is_null());
    EXPECT_TRUE(p["converged"].get<bool>());
    EXPECT_LE(p["nashconv_mean"].get<double>(), 1e-4);
    EXPECT_NEAR(p["nashconv_sum"].get<double>(), 2 * p["nashconv_mean"].get<double>(), 1e-15);
    EXPECT_GE(p["iterations"].get<int>(), 0);
    best = std::max(best, p["leader_payoff"].get<double>());
  }
  const json& b = doc["best"];
  EXPECT_EQ(b["leader_payoff"].get<double>(), best);
  EXPECT_LE(b["nashconv_mean"].get<double>(), 1e-4);
  EXPECT_TRUE(b.contains("certificate"));
  EXPECT_EQ(b["on_grid_edge"], json::array({"alpha_max", "beta_max"})) << "U grows with α and β on this grid";
  const json& options = doc["metadata"]["options"];
  EXPECT_EQ(options["learning"]["nashconv_tolerance"], 1e-4);
  EXPECT_EQ(options["learning"]["variant"], "expected");
  EXPECT_EQ(options["learning"]["algorithm"], "fp");
  EXPECT_EQ(options["learning"]["averaging"], "reach-weighted");
  EXPECT_EQ(options["alpha"], json::array({0.5, 1.0, 1.5}));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/grid.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/policy.json"));
  // The same run again writes the same bytes.
  const CliResult again = run_smg("price " + file + " --format json --quiet");
  EXPECT_EQ(again.out, r.out);
}

TEST(PriceCli, StorageGameProgressGoesToStderrAndTheTableSaysWhereTheBestPointLies) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  // U grows with α and β on this grid: the best point is its corner (1.5, 2).
  const CliResult r = run_smg("--progress price " + file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("pricing grid point 9/9, best U = "), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("best: alpha = 1.5, beta = 2, U = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warning: the best point lies on the grid's edge (the largest α (1.5) and the largest β (2))"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.err.find("pricing grid point"), r.err.find("pricing grid point 1/9")) << "progress from the first point";
  // --quiet keeps stderr empty; stdout does not depend on it.
  const CliResult quiet = run_smg("--progress price " + file + " --quiet");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;
  EXPECT_EQ(quiet.out, r.out);
}

TEST(PriceCli, RefinementIsNeverWorseThanTheGridsBest) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const CliResult r =
      run_smg("price " + file + " --refine nelder-mead --refine-max-evaluations 15 --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  const json& ref = doc["refinement"];
  EXPECT_GE(ref["best"]["leader_payoff"].get<double>(), doc["best"]["leader_payoff"].get<double>());
  EXPECT_LE(ref["evaluations"].get<int>(), 15);
  EXPECT_EQ(ref["start"]["leader_payoff"], doc["best"]["leader_payoff"]);
}

TEST(PriceCli, G2WithRefinementKeepsTheGridAndImprovesOrKeepsItsBest) {
  const std::string file = "'" + source_path("scenarios/example2_50_users.toml") + "'";
  const CliResult plain = run_smg("price " + file + " --format json --quiet");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const CliResult r = run_smg("price " + file + " --refine sbplx --refine-max-evaluations 40 --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json a = json::parse(plain.out), b = json::parse(r.out);
  EXPECT_EQ(a["grid"], b["grid"]);
  EXPECT_FALSE(a.contains("refinement"));
  EXPECT_EQ(a["best"], b["best"]) << "the grid search's best is the same with --refine";
  EXPECT_EQ(b["metadata"]["options"]["refine"]["method"], "sbplx");
  EXPECT_GE(b["refinement"]["best"]["leader_payoff"].get<double>(), a["best"]["leader_payoff"].get<double>());
}

void expect_rejected(const std::string& args, const std::string& message, int code, const TempDir& dir) {
  const CliResult r = run_smg(args + " --out '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, code) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << args;
}

TEST(PriceCli, RejectsBadSettingsWithoutOutput) {
  TempDir dir;
  const std::string price = "price " + example5_with_leader(dir);
  expect_rejected(price + " --nashconv-tolerance 0", "--nashconv-tolerance: value 0 is not allowed", 2, dir);
  expect_rejected(price + " --nashconv-tolerance -1e-4", "--nashconv-tolerance", 2, dir);
  expect_rejected(price + " --nashconv none", "--nashconv", 2, dir);
  expect_rejected(price + " --refine nelder-mead --refine-alpha-bounds 2:1", "--refine-alpha-bounds: 2:1 is inverted",
                  2, dir);
  expect_rejected(price + " --refine bobyqa --refine-beta-bounds 0:3", "--refine-beta-bounds", 2, dir);
  expect_rejected(price + " --refine-alpha-bounds 0.5:2", "needs a refinement method", 2, dir);
  expect_rejected(price + " --refine nelder-mead --refine-alpha-bounds 0.6:2",
                  "does not contain the grid's values 0.5..1.5", 2, dir);
  expect_rejected(price + " --refine newton", "--refine", 2, dir);
}

TEST(PriceCli, RejectsAStorageScenarioWithoutLeaderCosts) {
  TempDir dir;
  expect_rejected("price '" + source_path("scenarios/example5_2_users.toml") + "'", "leader: is missing", 1, dir);
}

// The regulator's constraints on G2's grid: the answer is feasible, the document says where it
// stands against each and which bind; an infeasible set, a bad value, and the storage game are refused.
TEST(PriceCli, ConstraintsKeepTheBestFeasiblePointAndSayWhichBind) {
  TempDir dir;
  const std::string file = "'" + source_path("scenarios/example2_50_users.toml") + "'";
  const std::string grid = " --alpha 15:25:11 --beta 15:25:11 --format json --quiet";
  const json free = json::parse(run_smg("price " + file + grid).out);
  const CliResult r =
      run_smg("price " + file + grid + " --price-cap 1.1 --bill-increase-max 0.05 --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  const json& c = doc["constraints"];
  EXPECT_EQ(c["given"], json({{"bill_increase_max", 0.05}, {"price_cap", 1.1}}));
  EXPECT_EQ(doc["metadata"]["options"]["constraints"], c["given"]);
  for (const json& check : c["at_best"]) {
    EXPECT_TRUE(check["holds"].get<bool>()) << check;
    EXPECT_LE(check["value"].get<double>(), check["limit"].get<double>() * (1 + 1e-9)) << check;
  }
  EXPECT_EQ(c["binding"], json::array({"price_cap"}));
  EXPECT_EQ(c["unconstrained_best"]["leader_payoff"], free["best"]["leader_payoff"]);
  EXPECT_LT(doc["best"]["leader_payoff"].get<double>(), free["best"]["leader_payoff"].get<double>());
  // Every feasible point of grid.csv is worth at most the answer; the answer's row says true.
  const std::string csv = read_text(dir / "out/grid.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "alpha,beta,leader_payoff,ne_gap,feasible");
  std::istringstream rows(csv.substr(csv.find('\n') + 1));
  int feasible = 0;
  for (std::string line; std::getline(rows, line);) {
    const bool ok = line.substr(line.rfind(',') + 1) == "true";
    const double u = std::stod(line.substr(line.find(',', line.find(',') + 1) + 1));
    if (!ok) continue;
    ++feasible;
    EXPECT_LE(u, doc["best"]["leader_payoff"].get<double>()) << line;
  }
  EXPECT_GT(feasible, 0);
  EXPECT_LT(feasible, 121);

  TempDir bad;
  expect_rejected("price " + file + grid + " --price-cap 1e-6",
                  "constraints: no point of the 11 × 11 grid satisfies them", 1, bad);
  expect_rejected("price " + file + grid + " --bill-increase-max -0.1", "--bill-increase-max", 2, bad);
  expect_rejected("price " + file + grid + " --revenue-min 10 --revenue-max 5", "inverted", 2, bad);
  expect_rejected("price " + example5_with_leader(bad) + " --quiet --peak-cap 3",
                  "constraints apply to the demand game G2", 2, bad);
}

}  // namespace
}  // namespace smg::testing
