// smg price on the storage game G1 (FP + MDP per grid point) and its refinement, through
// the binary: the documents, the grid-edge notice, bad inputs.
#include <gtest/gtest.h>

#include <sstream>

#include <fmt/format.h>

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

// --algorithm cce: every point learned by regret matching to CCE gap ≤ the tolerance, the
// certificate named as the CCE gap; the best point's policy is smg learn --algorithm cce's at
// those prices for as many iterations (the same policy, number for number), and its U too.
TEST(PriceCli, TheLeaderAgainstTheLearnedCceIsSmgLearnsCceAtTheBestPrices) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const CliResult r = run_smg("price " + file + " --algorithm cce --nashconv-tolerance 1e-3 --warm-start false " +
                              "--format json --quiet --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  ASSERT_EQ(doc["grid"].size(), 9u);
  double best = -1e300;
  for (const json& p : doc["grid"]) {
    EXPECT_TRUE(p["converged"].get<bool>());
    EXPECT_LE(p["cce_gap_mean"].get<double>(), 1e-3);
    EXPECT_FALSE(p.contains("nashconv_mean"));
    best = std::max(best, p["leader_payoff"].get<double>());
  }
  const json& b = doc["best"];
  EXPECT_EQ(b["leader_payoff"].get<double>(), best);
  EXPECT_EQ(b["certified"], "CCE gap");
  EXPECT_EQ(b["cce_gap_method"], "history tree (exact)");
  EXPECT_TRUE(b["certificate"].get<bool>());
  EXPECT_FALSE(b.contains("nashconv_mean"));
  EXPECT_FALSE(b.contains("nashconv_bound"));
  EXPECT_EQ(doc["metadata"]["options"]["learning"]["algorithm"], "cce");
  const auto csv = read_csv(dir / "out/grid.csv");
  ASSERT_EQ(csv.size(), 10u);
  EXPECT_EQ(csv.front(), (std::vector<std::string>{"alpha", "beta", "leader_payoff", "leader_standard_error", "exact",
                                                   "cce_gap_mean", "cce_gap_sum", "cce_gap_max", "cce_gap_method",
                                                   "iterations", "converged"}));
  // smg learn at the best prices, as many iterations.
  std::string text = read_text(source_path("scenarios/example5_2_users.toml"));
  const std::string prices = "alpha = 1\nbeta = 1.5\n";
  ASSERT_NE(text.find(prices), std::string::npos);
  text.replace(text.find(prices), prices.size(),
               fmt::format("alpha = {}\nbeta = {}\n", b["alpha"].get<double>(), b["beta"].get<double>()));
  write_text(dir / "at_best.toml", text + "\n[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 1\n");
  const CliResult l = run_smg("learn '" + (dir / "at_best.toml").string() + "' --algorithm cce --iterations " +
                              std::to_string(b["iterations"].get<std::int64_t>()) +
                              " --checkpoint-every 10 --quiet --out '" + (dir / "learn").string() + "'");
  ASSERT_EQ(l.exit_code, 0) << l.err;
  json priced = json::parse(read_text(dir / "out/policy.json")), learned = json::parse(read_text(dir / "learn/policy.json"));
  priced.erase("metadata"), learned.erase("metadata");
  EXPECT_EQ(priced, learned);
  const json learn_doc = json::parse(read_text(dir / "learn/learn.json"));
  EXPECT_EQ(learn_doc["cce_gap"].back()["mean_per_user"], b["cce_gap_mean"]);
  EXPECT_EQ(learn_doc["evaluation"]["leader_payoff"], b["leader_payoff"]);
  // The table names the certificate.
  const CliResult table = run_smg("price " + file + " --algorithm cce --nashconv-tolerance 1e-3");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("each point to CCE gap <= 0.001 per user"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("of the learned mixture"), std::string::npos) << table.out;
  // What compares NashConv is refused, naming the flag, nothing written.
  TempDir empty;
  expect_rejected("price " + file + " --algorithm cce --refine nelder-mead", "--refine", 2, empty);
  expect_rejected("price " + file + " --algorithm cce --bound information-relaxation",
                  "--bound-penalty: markov is not allowed with algorithm = cce", 2, empty);
}

// The CCE gap's information-relaxation bound on the leader's answer (issue 22 §3 in smg price):
// each point's mixture is walked along the bound's paths while it is learned, and the answer's
// bound is the one smg learn --algorithm cce --bound gives at the best prices.
TEST(PriceCli, TheLeadersCceAnswerCarriesTheBoundSmgLearnGives) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const std::string bound = " --bound information-relaxation --bound-penalty none";
  const CliResult r = run_smg("price " + file + " --algorithm cce --nashconv-tolerance 1e-3 --warm-start false" +
                              bound + " --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  const json& b = doc["best"];
  ASSERT_TRUE(b.contains("cce_gap_bound")) << b;
  EXPECT_FALSE(b.contains("nashconv_bound"));
  // A bound on the gap: at least the exact CCE gap of the same mixture.
  EXPECT_GE(b["cce_gap_bound"]["mean_per_user"].get<double>(), b["cce_gap_mean"].get<double>() - 1e-12);
  std::string text = read_text(source_path("scenarios/example5_2_users.toml"));
  const std::string prices = "alpha = 1\nbeta = 1.5\n";
  ASSERT_NE(text.find(prices), std::string::npos);
  text.replace(text.find(prices), prices.size(),
               fmt::format("alpha = {}\nbeta = {}\n", b["alpha"].get<double>(), b["beta"].get<double>()));
  write_text(dir / "at_best.toml", text + "\n[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 1\n");
  const CliResult l = run_smg("learn '" + (dir / "at_best.toml").string() + "' --algorithm cce --iterations " +
                              std::to_string(b["iterations"].get<std::int64_t>()) + " --checkpoint-every 10" + bound +
                              " --format json --quiet");
  ASSERT_EQ(l.exit_code, 0) << l.err;
  EXPECT_EQ(json::parse(l.out)["cce_gap_bound"], b["cce_gap_bound"]);
  const CliResult table = run_smg("price " + file + " --algorithm cce --nashconv-tolerance 1e-3" + bound);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("  CCE gap bound <= "), std::string::npos) << table.out;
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
  expect_rejected(price + " --bound sometimes", "--bound", 2, dir);
  expect_rejected(price + " --bound information-relaxation --bound-samples 1", "--bound-samples: value 1", 2, dir);
  expect_rejected(price + " --bound-penalty exact", "--bound-penalty", 2, dir);
  expect_rejected("price '" + source_path("scenarios/example2_50_users.toml") + "' --bound information-relaxation",
                  "--bound: information-relaxation applies to the storage game G1", 2, dir);
}

// --bound information-relaxation: the answer's bound (price.json's best.nashconv_bound) is what
// smg evaluate --bound computes for the policy.json price wrote, at the same prices (a grid of
// the scenario's own α = 1, β = 1.5) with the same seed; exact over Example 5's 3 renewable
// paths, sampled over 2. Exact, it is at least the history-tree NashConv beside it.
TEST(PriceCli, TheAnswersBoundIsSmgEvaluatesBoundOfTheSamePolicy) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  for (const std::string samples : {"1000", "2"}) {
    const std::string out = (dir / ("out" + samples)).string();
    const std::string bound = " --seed 3 --bound information-relaxation --bound-samples " + samples;
    const CliResult r =
        run_smg("price " + file + " --alpha 1 --beta 1.5 --format json --quiet --out '" + out + "'" + bound);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json doc = json::parse(r.out);
    const json& best = doc["best"];
    ASSERT_TRUE(best.contains("nashconv_bound")) << best.dump();
    const json& b = best["nashconv_bound"];
    const CliResult e =
        run_smg("evaluate " + file + " --policy '" + out + "/policy.json' --format json --quiet" + bound);
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const json evaluated = json::parse(e.out);
    const json& eb = evaluated["nashconv_bound"];
    EXPECT_EQ(b["nashconv_mean"], eb["mean_per_user"]) << samples;
    EXPECT_EQ(b["nashconv_sum"], eb["sum_over_users"]) << samples;
    EXPECT_EQ(b["standard_error"], eb["standard_error"]) << samples;
    EXPECT_EQ(b["confidence_bound"], eb["confidence_bound"]) << samples;
    EXPECT_EQ(b["nashconv_method"], eb["method"]) << samples;
    EXPECT_EQ(doc["metadata"]["options"]["bound"], evaluated["metadata"]["options"]["bound"]);
    EXPECT_EQ(b["kind"], "information relaxation");
    if (samples == "1000") {
      EXPECT_EQ(b["certificate"], true);
      EXPECT_EQ(b["exact"], true);
      EXPECT_EQ(b["paths"], 3);
      EXPECT_EQ(b["confidence_level"], 1.0);
      // The checkpoints' NashConv is the exact history tree here (a small tree).
      EXPECT_EQ(best["nashconv_method"].get<std::string>().rfind("history tree", 0), 0u) << best["nashconv_method"];
      EXPECT_GE(b["nashconv_mean"].get<double>(), best["nashconv_mean"].get<double>() - 1e-12);
    } else {
      EXPECT_EQ(b["certificate"], "statistical");
      EXPECT_EQ(b["exact"], false);
      EXPECT_EQ(b["paths"], 2);
      EXPECT_EQ(b["seed"], 3);
      EXPECT_EQ(b["confidence_level"], 0.977);
    }
    // The table has the bound's line; progress names the phase.
    const CliResult table = run_smg("--progress price " + file + " --alpha 1 --beta 1.5" + bound);
    ASSERT_EQ(table.exit_code, 0) << table.err;
    EXPECT_NE(table.out.find("  NashConv bound <= "), std::string::npos) << table.out;
    EXPECT_NE(table.err.find("bounding NashConv of the answer (α = 1, β = 1.5) by information relaxation over " +
                             std::string(samples == "2" ? "2 paths (sampled, seed 3)" : "3 paths (every path, exact)")),
              std::string::npos)
        << table.err;
  }
}

// --bound auto (the default): the answer is bounded only when its NashConv is no certificate.
// With --nashconv markov the tree still certifies it (no bound); with a node limit below the
// tree, nothing does, and the bound stands beside the Markov NashConv, at least the exact tree
// NashConv (computed without the limit).
TEST(PriceCli, AutoBoundsTheAnswerOnlyWhereNoTreeCertifiesIt) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const std::string price = "price " + file + " --alpha 1 --beta 1.5 --format json --quiet --nashconv markov";
  const CliResult markov = run_smg(price);
  ASSERT_EQ(markov.exit_code, 0) << markov.err;
  const json m = json::parse(markov.out)["best"];
  ASSERT_TRUE(m.contains("tree_certificate")) << m.dump();
  EXPECT_FALSE(m.contains("nashconv_bound"));
  EXPECT_FALSE(json::parse(markov.out)["metadata"]["options"].contains("bound"));
  // Both where asked for: the bound is at least the exact tree NashConv.
  const json both = json::parse(run_smg(price + " --bound information-relaxation").out)["best"];
  ASSERT_TRUE(both.contains("nashconv_bound") && both.contains("tree_certificate")) << both.dump();
  EXPECT_GE(both["nashconv_bound"]["nashconv_mean"].get<double>(),
            both["tree_certificate"]["nashconv_mean"].get<double>() - 1e-12);
  EXPECT_EQ(both["nashconv_mean"], m["nashconv_mean"]) << "the bound changes nothing else";
  // No tree under the node limit: auto bounds it.
  const CliResult limited = run_smg(price + " --node-limit 3");
  ASSERT_EQ(limited.exit_code, 0) << limited.err;
  const json l = json::parse(limited.out)["best"];
  EXPECT_FALSE(l.contains("tree_certificate"));
  ASSERT_TRUE(l.contains("nashconv_bound")) << l.dump();
  EXPECT_EQ(l["nashconv_bound"]["certificate"], true);
  EXPECT_GE(l["nashconv_bound"]["nashconv_mean"].get<double>(),
            both["tree_certificate"]["nashconv_mean"].get<double>() - 1e-12);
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
  expect_rejected("price " + file + grid + " --search exact --bill-increase-max 0.05",
                  "--bill-increase-max: is not allowed with search = exact", 2, bad);
}

// The bill constraint on the storage game G1 with a utility table and batteries (Example 5):
// the flat tariff's bills come from the users' MDP responses to the revenue-neutral price of the
// equilibrium at the scenario's prices; the answer keeps the group's bill within 5 % of its flat
// bill, is worth at most the unconstrained answer, and the document names the group that binds.
TEST(PriceCli, TheBillConstraintBindsOnAStorageGameWithAUtilityTable) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const json free = json::parse(run_smg("price " + file + " --format json --quiet").out);
  const CliResult r = run_smg("price " + file + " --format json --quiet --bill-increase-max 0.05");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  const json& c = doc["constraints"];
  EXPECT_EQ(c["given"], json({{"bill_increase_max", 0.05}}));
  EXPECT_EQ(c["binding"], json::array({"bill_increase_max[users[0]]"}));
  ASSERT_TRUE(c.contains("bills_flat_price"));
  const double flat = c["bills_flat_price"].get<double>();
  EXPECT_GT(flat, 0);
  ASSERT_EQ(c["at_best"].size(), 1u);
  const json& check = c["at_best"][0];
  EXPECT_EQ(check["name"], "bill_increase_max[users[0]]");
  EXPECT_TRUE(check["holds"].get<bool>()) << check;
  EXPECT_LE(check["value"].get<double>(), check["limit"].get<double>() * (1 + 1e-9)) << check;
  EXPECT_LE(doc["best"]["leader_payoff"].get<double>(), free["best"]["leader_payoff"].get<double>());
  EXPECT_EQ(c["unconstrained_best"]["leader_payoff"], free["best"]["leader_payoff"]);
  int feasible = 0;
  for (const json& p : doc["grid"]) {
    if (!p["feasible"].get<bool>()) continue;
    ++feasible;
    EXPECT_LE(p["leader_payoff"].get<double>(), doc["best"]["leader_payoff"].get<double>()) << p;
  }
  EXPECT_GT(feasible, 0);
  EXPECT_LT(feasible, 9);
  // The table names the flat price and the group.
  const CliResult table = run_smg("price " + file + " --quiet --bill-increase-max 0.05");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find(fmt::format("bills against the flat tariff at {:.6g}", flat)), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("binding: bill_increase_max[users[0]]"), std::string::npos) << table.out;
  // A bad value is refused as before, before any solving.
  TempDir bad;
  expect_rejected("price " + file + " --quiet --bill-increase-max -0.1", "--bill-increase-max", 2, bad);
  expect_rejected("price " + file + " --quiet --bill-increase-max nan", "--bill-increase-max", 2, bad);
}

// The exact search under constraints (issue 21 §2): the answer holds every constraint, is worth at
// least every feasible point of a fine grid and at most the optimum without them, and the
// constraint that optimum breaks is named as binding; a box no price of which satisfies them is
// an error with the nearest miss, and revenue with the per-stage rule is refused.
TEST(PriceCli, TheExactSearchUnderConstraintsBeatsEveryFeasibleGridPoint) {
  TempDir dir;
  const std::string file = "'" + source_path("scenarios/example2_50_users.toml") + "'";
  const std::string box = " --exact-alpha-bounds 15:25 --exact-beta-bounds 15:25 --format json --quiet";
  const std::string limits = " --price-cap 1.1 --revenue-min 1000";
  const json free = json::parse(run_smg("price " + file + " --search exact" + box).out);
  const CliResult grid = run_smg("price " + file + " --alpha 15:25:101 --beta 15:25:101 --format json --quiet" + limits);
  ASSERT_EQ(grid.exit_code, 0) << grid.err;
  const CliResult r = run_smg("price " + file + " --search exact" + box + limits + " --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(json::parse(read_text(dir / "out/price.json")), doc);
  const json& c = doc["constraints"];
  EXPECT_EQ(c["given"], json({{"price_cap", 1.1}, {"revenue_min", 1000.0}}));
  ASSERT_EQ(c["at_best"].size(), 2u);
  for (const json& check : c["at_best"]) EXPECT_TRUE(check["holds"].get<bool>()) << check;
  EXPECT_LE(c["at_best"][1]["value"].get<double>(), 1.1 * (1 + 1e-9));
  EXPECT_EQ(c["binding"], json::array({"price_cap"}));
  EXPECT_EQ(c["unconstrained_best"]["leader_payoff"], free["exact"]["leader_payoff"]);
  EXPECT_EQ(c["unconstrained_supremum"], free["exact"]["supremum"]);
  const double u = doc["exact"]["leader_payoff"].get<double>();
  EXPECT_TRUE(doc["exact"]["converged"].get<bool>());
  EXPECT_GE(u, json::parse(grid.out)["best"]["leader_payoff"].get<double>());
  EXPECT_LT(u, free["exact"]["leader_payoff"].get<double>());
  const CliResult table = run_smg("price " + file + " --search exact --quiet --exact-alpha-bounds 15:25 "
                                  "--exact-beta-bounds 15:25" + limits);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("constraints at the best feasible point:"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("binding: price_cap (the optimum without them, alpha = "), std::string::npos) << table.out;

  TempDir bad;
  expect_rejected("price " + file + " --search exact" + box + " --peak-cap 60",
                  "constraints: no price in the box satisfies them (the branch and bound proved it); the nearest point "
                  "evaluated",
                  1, bad);
  std::string text = read_text(source_path("scenarios/example2_50_users.toml"));
  const std::string from = "alpha = 19\nbeta = 20\n";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(),
               "rule = \"per-stage\"\nalpha = [19, 19, 19, 19, 19, 19, 19]\nbeta = [20, 20, 20, 20, 20, 20, 20]\n");
  const std::string grid_table = "[pricing.grid]   # Example 4\nalpha = [19, 20, 21]\nbeta = [19, 20, 21]\n";
  ASSERT_NE(text.find(grid_table), std::string::npos);
  text.erase(text.find(grid_table), grid_table.size());
  write_text(dir / "per_stage.toml", text);
  expect_rejected("price '" + (dir / "per_stage.toml").string() + "' --search exact" + box + " --revenue-max 900",
                  "--revenue-max: is not allowed with search = exact and the per-stage rule", 2, bad);
  const CliResult capped =
      run_smg("price '" + (dir / "per_stage.toml").string() + "' --search exact" + box + " --price-cap 1.1");
  ASSERT_EQ(capped.exit_code, 0) << capped.err;
  const json per_stage = json::parse(capped.out);
  EXPECT_TRUE(per_stage["constraints"]["at_best"][0]["holds"].get<bool>());
  // Stage by stage the per-stage rule holds the study rule's answer: at least its U.
  EXPECT_GE(per_stage["exact"]["supremum"].get<double>(), u);
}

// The constraints on the storage game G1 (issue 21): the answer is the best grid point that
// grid.csv marks feasible, price.json's constraints block checks it and names what binds, and
// every point's check in price.json agrees with grid.csv's column.
TEST(PriceCli, ConstraintsOnTheStorageGameKeepTheBestFeasiblePoint) {
  TempDir dir;
  const std::string file = example5_with_leader(dir);
  const CliResult r = run_smg("price " + file + " --quiet --revenue-max 5 --peak-cap 7 --out '" +
                              (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("constraints at the best feasible point:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("binding: revenue_max (the best of all points"), std::string::npos) << r.out;
  const json doc = json::parse(read_text(dir / "out/price.json"));
  const json& c = doc["constraints"];
  EXPECT_EQ(c["given"], json({{"revenue_max", 5.0}, {"peak_cap", 7.0}}));
  EXPECT_EQ(c["binding"], json({"revenue_max"}));
  ASSERT_EQ(c["at_best"].size(), 2u);
  for (const json& check : c["at_best"]) {
    EXPECT_TRUE(check["holds"].get<bool>()) << check;
    EXPECT_LE(check["value"].get<double>(), check["limit"].get<double>()) << check;
  }
  std::istringstream rows(read_text(dir / "out/grid.csv"));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "feasible");
  double best_feasible = -1e300, best_any = -1e300;
  std::size_t k = 0, feasible = 0;
  for (; std::getline(rows, line); ++k) {
    const bool ok = line.substr(line.rfind(',') + 1) == "true";
    const json& point = doc["grid"][k];
    EXPECT_EQ(point["feasible"].get<bool>(), ok) << line;
    const double u = point["leader_payoff"].get<double>();
    best_any = std::max(best_any, u);
    if (ok) best_feasible = std::max(best_feasible, u), ++feasible;
  }
  EXPECT_EQ(k, 9u);
  EXPECT_GT(feasible, 0u);
  EXPECT_LT(feasible, 9u);
  EXPECT_EQ(doc["best"]["leader_payoff"].get<double>(), best_feasible);
  EXPECT_EQ(c["unconstrained_best"]["leader_payoff"].get<double>(), best_any);
  EXPECT_LT(best_feasible, best_any);
}

// search = exact on the study's 50-user scenario over α, β ∈ [15, 25]: the certified supremum
// is ≥ the best of the 101 × 101 grid and of its Nelder–Mead refinement, both run here.
TEST(PriceCli, ExactSearchIsAtLeastTheFineGridAndItsRefinement) {
  TempDir dir;
  const std::string file = "'" + source_path("scenarios/example2_50_users.toml") + "'";
  const std::string box = " --alpha 15:25:101 --beta 15:25:101";
  const CliResult grid = run_smg("price " + file + box + " --refine nelder-mead --format json --quiet");
  ASSERT_EQ(grid.exit_code, 0) << grid.err;
  const json g = json::parse(grid.out);
  const double grid_best = g["best"]["leader_payoff"].get<double>();
  const double refined = g["refinement"]["best"]["leader_payoff"].get<double>();
  ASSERT_EQ(g["grid"].size(), 101u * 101u);
  const CliResult r =
      run_smg("price " + file + box + " --search exact --format json --quiet --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(json::parse(read_text(dir / "out/price.json")), doc);
  EXPECT_FALSE(std::filesystem::exists(dir / "out/grid.csv")) << "no grid is solved";
  const json& x = doc["exact"];
  EXPECT_EQ(x["box"]["alpha"], json::array({15.0, 25.0}));
  EXPECT_EQ(x["box"]["beta"], json::array({15.0, 25.0}));
  const double sup = x["supremum"].get<double>(), u = x["leader_payoff"].get<double>();
  EXPECT_GE(sup, grid_best);
  EXPECT_GE(sup, refined);
  EXPECT_GE(u, sup - 1e-9 * sup);
  EXPECT_GE(u, refined);
  EXPECT_TRUE(x["converged"].get<bool>());
  EXPECT_TRUE(x["attained"].is_boolean());
  EXPECT_GT(x["boxes"].get<int>(), 1);
  EXPECT_EQ(x["tolerance"], 1e-9);
  EXPECT_NE(x["tie_rule"].get<std::string>().find("not taken"), std::string::npos);
  EXPECT_EQ(x["best"]["ne_gap"], 0.0);
  EXPECT_EQ(x["best"]["stages"].size(), 21u);
  EXPECT_EQ(doc["metadata"]["options"]["search"], "exact");
  EXPECT_EQ(doc["metadata"]["options"]["exact"]["alpha_bounds"], json::array({15.0, 25.0}));
  const double a = x["best"]["alpha"].get<double>(), b = x["best"]["beta"].get<double>();
  EXPECT_TRUE(a >= 15 && a <= 25 && b >= 15 && b <= 25) << a << ", " << b;
  const CliResult table = run_smg("price " + file + box + " --search exact --quiet");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("supremum of U over the box"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("tie rule:"), std::string::npos) << table.out;
}

// The per-stage rule: refused by the grid search (as before), searched stage by stage exactly.
TEST(PriceCli, ExactSearchOfThePerStageRuleReturnsOneAlphaAndBetaPerStage) {
  TempDir dir;
  std::string text = read_text(source_path("scenarios/example2_50_users.toml"));
  const std::string from = "alpha = 19\nbeta = 20\n";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(),
               "rule = \"per-stage\"\nalpha = [19, 19, 19, 19, 19, 19, 19]\nbeta = [20, 20, 20, 20, 20, 20, 20]\n");
  // The per-stage rule has no grid (the scenario reader refuses one): the box is given.
  const std::string grid = "[pricing.grid]   # Example 4\nalpha = [19, 20, 21]\nbeta = [19, 20, 21]\n";
  ASSERT_NE(text.find(grid), std::string::npos);
  text.erase(text.find(grid), grid.size());
  write_text(dir / "per_stage.toml", text);
  const std::string file = "'" + (dir / "per_stage.toml").string() + "'";
  expect_rejected("price " + file, "smg price searches the (α, β) of the study and two-tier rules", 1, dir);
  const std::string box = " --exact-alpha-bounds 19:21 --exact-beta-bounds 19:21";
  const CliResult r = run_smg("price " + file + " --search exact --format json --quiet" + box);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json x = json::parse(r.out)["exact"];
  ASSERT_EQ(x["best"]["alpha"].size(), 7u);
  ASSERT_EQ(x["best"]["beta"].size(), 7u);
  ASSERT_EQ(x["problems"].size(), 7u);
  EXPECT_EQ(x["box"]["alpha"], json::array({19.0, 21.0}));
  EXPECT_TRUE(x["converged"].get<bool>());
  // At least the study rule's exact optimum over the same box (one α, β for all stages).
  const CliResult study = run_smg("price '" + source_path("scenarios/example2_50_users.toml") +
                                  "' --search exact --format json --quiet" + box);
  ASSERT_EQ(study.exit_code, 0) << study.err;
  EXPECT_GE(x["supremum"].get<double>(), json::parse(study.out)["exact"]["leader_payoff"].get<double>());
}

TEST(PriceCli, ExactSearchRejectsBadSettingsWithoutOutput) {
  TempDir dir;
  const std::string g2 = "price '" + source_path("scenarios/example2_50_users.toml") + "'";
  expect_rejected(g2 + " --search exact --solver fip", "--solver: fip is not allowed with search = exact", 2, dir);
  expect_rejected(g2 + " --search exact --exact-alpha-bounds 25:15", "--exact-alpha-bounds: 25:15 is inverted", 2,
                  dir);
  expect_rejected(g2 + " --search exact --exact-beta-bounds 0:15", "--exact-beta-bounds", 2, dir);
  expect_rejected(g2 + " --search exact --exact-max-boxes 0", "--exact-max-boxes", 2, dir);
  expect_rejected(g2 + " --search exact --exact-tolerance 0", "--exact-tolerance", 2, dir);
  expect_rejected(g2 + " --search exact --refine nelder-mead", "--refine", 2, dir);
  expect_rejected(g2 + " --exact-alpha-bounds 15:25", "needs search = exact", 2, dir);
  expect_rejected(g2 + " --search newton", "--search", 2, dir);
  // A price nonlinear in demand has no step totals to bound; a scenario whose [solver] is fip is
  // named by its key (a flag is a usage error, the file's key a bad input).
  const std::string two_tier = "price '" + source_path("tests/data/tariffs/two_tier_50_users.toml") + "'";
  expect_rejected(two_tier + " --search exact", "pricing.rule: is \"two-tier\"; search = exact needs a price affine", 1,
                  dir);
  std::string study = read_text(source_path("tests/data/tariffs/two_tier_50_users.toml"));
  study.replace(study.find("\nrule = \"two-tier\"") + 1, 17, "rule = \"study\"");
  for (const char* key : {"threshold", "alpha_high"}) {
    const std::size_t at = study.find(std::string("\n") + key + " =");
    study.erase(at + 1, study.find('\n', at + 1) - at);
  }
  write_text(dir / "fip.toml", study);
  expect_rejected("price '" + (dir / "fip.toml").string() + "' --search exact", "fip.toml: solver.method: fip is not allowed", 1,
                  dir);
  // The storage game G1: not G2, a bad input for this search (exit 1).
  expect_rejected("price " + example5_with_leader(dir) + " --search exact",
                  "search = exact applies to the demand game G2 only", 1, dir);
}

// --compare lays the answer beside the flat tariff, the scenario's prices and the per-stage rule's
// exact optimum. The per-stage rule holds the study rule (α_t = α for every t), so its optimum over
// the same box is at least the best grid point's U; each tariff's bills sum to its revenue.
TEST(PriceCli, CompareLaysTheAnswerBesideFlatTheScenarioAndThePerStageOptimum) {
  const std::string file = "'" + source_path("scenarios/example2_50_users.toml") + "'";
  const CliResult r = run_smg("price " + file + " --alpha 15:25:11 --beta 15:25:11 --compare --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  const json& c = doc["comparison"];
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0]["tariff"], "flat");
  EXPECT_EQ(c[1]["tariff"], "time_of_use_best");
  EXPECT_EQ(c[2]["tariff"], "scenario");
  EXPECT_EQ(c[3]["tariff"], "best");
  EXPECT_EQ(c[4]["tariff"], "per_stage_best");
  EXPECT_EQ(c[3]["leader_payoff"], doc["best"]["leader_payoff"]);
  EXPECT_GE(c[4]["leader_payoff"].get<double>(), doc["best"]["leader_payoff"].get<double>());
  for (const json& t : c) {
    double bills = 0;
    for (const json& b : t["bills"]) bills += b["total"].get<double>();
    EXPECT_NEAR(bills, t["revenue"].get<double>(), 1e-9 * t["revenue"].get<double>()) << t["tariff"];
  }
  // The scenario's own prices: what smg solve reports for them.
  const json solved = json::parse(run_smg("solve " + file + " --format json --quiet").out);
  EXPECT_EQ(c[2]["leader_payoff"], solved["leader_payoff"]);
  // The table says it too; the storage game is refused (exit 2, nothing written).
  const CliResult table = run_smg("price " + file + " --alpha 15:25:11 --beta 15:25:11 --compare --quiet");
  EXPECT_NE(table.out.find("tariffs compared (G2):"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("[2] time_of_use_best"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("[5] per_stage_best"), std::string::npos) << table.out;
  TempDir dir;
  expect_rejected("price " + example5_with_leader(dir) + " --quiet --compare", "--compare: applies to the demand game G2",
                  2, dir);
}

// The best time-of-use tariff in --compare: the default blocks cut the 7 stages in three; finer
// blocks can only do better (each coarse tariff is one of theirs), one block is at least as good as
// the revenue-neutral flat price (a flat tariff is a one-block one), and the supremum bounds U.
TEST(PriceCli, CompareHoldsTheBestTimeOfUseTariffOnItsBlocks) {
  const std::string file = "'" + source_path("scenarios/example2_50_users.toml") + "'";
  auto tou = [&](const std::string& blocks) {
    const CliResult r = run_smg("price " + file + " --alpha 19:21:3 --beta 19:21:3 --compare --format json --quiet" +
                                (blocks.empty() ? "" : " --compare-blocks " + blocks));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const json doc = json::parse(r.out);
    EXPECT_EQ(doc["comparison"][1]["tariff"], "time_of_use_best");
    return std::pair{doc["comparison"][1], doc["comparison"][0]};
  };
  const auto [three, flat] = tou("");
  const json& o = three["optimum"];
  ASSERT_EQ(o["blocks"].size(), 3u);
  EXPECT_EQ(o["blocks"][0]["first_stage"], 1);
  EXPECT_EQ(o["blocks"][0]["last_stage"], 2);
  EXPECT_EQ(o["blocks"][2]["last_stage"], 7);
  const double sup = o["supremum"].get<double>(), u = three["leader_payoff"].get<double>();
  EXPECT_LE(u, sup + 1e-12 * std::abs(sup));
  EXPECT_GE(u, sup - 1e-9 * std::max(1.0, std::abs(sup)));
  EXPECT_NE(three["label"].get<std::string>().find("exact optimum"), std::string::npos);
  const double one = tou("1-7").first["optimum"]["supremum"].get<double>();
  const double seven = tou("1,2,3,4,5,6,7").first["optimum"]["supremum"].get<double>();
  EXPECT_GE(one, flat["leader_payoff"].get<double>());
  EXPECT_GE(sup, one - 1e-9 * std::abs(one));
  EXPECT_GE(seven, sup - 1e-9 * std::abs(sup));
  // Bad blocks are usage errors naming the flag (exit 2, nothing written).
  TempDir dir;
  const std::string out = " --alpha 19 --beta 20";
  expect_rejected("price " + file + out + " --compare --compare-blocks 1-3,5-7", "--compare-blocks", 2, dir);
  expect_rejected("price " + file + out + " --compare --compare-blocks 1-4,4-7", "--compare-blocks", 2, dir);
  expect_rejected("price " + file + out + " --compare --compare-blocks 1-8", "--compare-blocks", 2, dir);
  expect_rejected("price " + file + out + " --compare-blocks 1-7", "--compare-blocks: needs compare", 2, dir);
}

}  // namespace
}  // namespace smg::testing
