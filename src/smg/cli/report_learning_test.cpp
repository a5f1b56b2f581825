// smg report on the storage scenarios (FP + MDP): the learning figures and files, the same
// learning as smg learn, byte reproducibility, bad learning options.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "report_checks.hpp"

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

// smg report on the storage scenarios: Example 3 (storage, linear utility: G2 on the lifted
// game and FP + MDP) and Example 5 (a utility table: FP + MDP only, G2 left out); under ctest
// the fixtures example3 and example5 of CMakeLists.txt, run once for all the suite's tests.
// Example 5's figures are drawn; Example 3's by a stub (its G2 figures are those of
// ReportCommand, its learning figures those of Example 5), which saves most of the time.
class ReportLearning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    fs::create_directories(dir_->path() / "3");
    fs::create_directories(dir_->path() / "5");
    example3_ = std::make_unique<SharedReport>(shared_report("example3",
                                                             {"report", source_path("scenarios/example3_3_users.toml"),
                                                              "--seed", "3", "--plotter", stub_plotter(), "--quiet"},
                                                             dir_->path() / "3"));
    example5_ = std::make_unique<SharedReport>(shared_report(
        "example5", {"report", source_path("scenarios/example5_2_users.toml"), "--quiet"}, dir_->path() / "5"));
  }
  static void TearDownTestSuite() {
    example3_.reset();
    example5_.reset();
    dir_.reset();
  }
  /// The reports of Example 3 and of Example 5.
  static const fs::path& r3() { return example3_->dir; }
  static const fs::path& r5() { return example5_->dir; }
  static const CliResult& example3() { return example3_->result; }
  static const CliResult& example5() { return example5_->result; }

 private:
  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<SharedReport> example3_, example5_;
};

std::unique_ptr<TempDir> ReportLearning::dir_;
std::unique_ptr<SharedReport> ReportLearning::example3_;
std::unique_ptr<SharedReport> ReportLearning::example5_;

// Examples 3 and 5 have storage: the storage-profile figure and its file too.
const std::vector<std::string> kLearningFigures = {"figures/nashconv.png", "figures/action_probabilities.png",
                                                   "figures/storage_profile.png"};
const std::vector<std::string> kLearningFiles = {
    "learn/learn.json", "learn/nashconv.csv", "learn/classes.csv",        "learn/action_probabilities.csv",
    "learn/policy.csv", "learn/policy.json",  "learn/storage_profile.csv"};

/// `drawn`: the figures are drawn (else a stub wrote them, empty).
void expect_learning_report(const fs::path& report, bool drawn) {
  for (const std::string& f : kLearningFiles) EXPECT_TRUE(fs::is_regular_file(report / f)) << f;
  for (const std::string& f : kLearningFigures) {
    EXPECT_TRUE(fs::is_regular_file(report / f)) << f;
    if (!drawn) continue;
    expect_printable_png(report / f);
    expect_svg(report / fs::path(f).replace_extension(".svg"));
  }
  const std::string html = read_text(report / "index.html");
  const std::vector<std::string> refs = references(html);
  const std::set<std::string> seen(refs.begin(), refs.end());
  for (const std::string& r : refs) EXPECT_TRUE(fs::is_regular_file(report / r)) << r << " does not exist";
  for (const std::string& f : kLearningFigures) EXPECT_TRUE(seen.count(f)) << f << " is not shown on the page";
  for (const std::string& f : kLearningFiles) EXPECT_TRUE(seen.count(f)) << f << " is not listed on the page";
  // The final NashConv on the page is the last row of learn/nashconv.csv.
  const auto trace = read_csv(report / "learn/nashconv.csv");
  ASSERT_GE(trace.size(), 3u);
  EXPECT_EQ(trace.front(),
            (std::vector<std::string>{"iteration", "nashconv_sum_over_users", "nashconv_mean_per_user", "method"}));
  EXPECT_EQ(trace.back()[0], "1000");  // the default --learn-iterations
  const double sum = std::stod(trace.back()[1]), mean = std::stod(trace.back()[2]);
  const std::string final_row = fmt::format(
      "<tr><th>final NashConv (iteration 1000): per user / summed over users (money, units of the scenario)</th>"
      "<td>{:.6g} / {:.6g}</td></tr>",
      mean, sum);
  EXPECT_NE(html.find(final_row), std::string::npos) << final_row;
  EXPECT_NE(html.find("<td>" + trace.back()[3] + "</td>"), std::string::npos) << trace.back()[3];
  EXPECT_NE(
      html.find(fmt::format("final NashConv {:.6g} per user ({:.6g} summed over users) at iteration 1000", mean, sum)),
      std::string::npos);
  // The final policy's NashConv bound beside it, named by its class, as learn/learn.json has it; on
  // these small games every renewable path is enumerated, and the bound is at least the exact
  // history-tree NashConv of the last row.
  const nlohmann::json bound = nlohmann::json::parse(read_text(report / "learn/learn.json"))["nashconv_bound"];
  ASSERT_TRUE(bound.is_object());
  EXPECT_TRUE(bound["exact"].get<bool>());
  const std::string bound_row = fmt::format(
      "<tr><th>NashConv bound of the final policy by information relaxation, per user / summed over users (money, "
      "units of the scenario)</th><td>≤ {:.6g} / {:.6g} ({}; a certificate)</td></tr>",
      bound["mean_per_user"].get<double>(), bound["sum_over_users"].get<double>(), bound["method"].get<std::string>());
  EXPECT_NE(html.find(bound_row), std::string::npos) << bound_row;
  if (trace.back()[3].rfind("history tree", 0) == 0) {
    EXPECT_GE(bound["mean_per_user"].get<double>(), mean - 1e-12);
  }
  // No "left out" note about learning any more.
  EXPECT_EQ(html.find("learning panels"), std::string::npos);
}

TEST_F(ReportLearning, Example2HasTheLearningFiguresAndTheDemandGame) {
  ASSERT_EQ(example3().exit_code, 0) << example3().err;
  EXPECT_EQ(example3().err, "");
  expect_learning_report(r3(), false);
  for (const char* f : {"solve/summary.json", "fip/fip_trace.csv", "figures/stages.png", "figures/fip_convergence.png"})
    EXPECT_TRUE(fs::is_regular_file(r3() / f)) << f;                // G2 applies to the lifted game
  for (const auto& entry : fs::recursive_directory_iterator(r3())) {  // no temporary file; the manifests
    if (entry.path().filename() != ".smg-output") {
      EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
    }
  }
}

TEST_F(ReportLearning, Example2LearnsExactlyAsSmgLearn) {
  ASSERT_EQ(example3().exit_code, 0) << example3().err;
  TempDir learn;
  const CliResult r =
      run_smg("learn " + quote(source_path("scenarios/example3_3_users.toml")) +
              " --iterations 1000 --seed 3 --bound information-relaxation --out " + quote(learn / "l") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& f : kLearningFiles) {
    const std::string name = fs::path(f).filename().string();
    EXPECT_EQ(read_text(r3() / f), read_text(learn / "l" / name)) << f << " differs from smg learn's";
  }
}

TEST_F(ReportLearning, Example3WithAUtilityTableLeavesOutTheDemandGame) {
  ASSERT_EQ(example5().exit_code, 0) << example5().err;
  EXPECT_EQ(example5().err, "");
  expect_learning_report(r5(), true);
  for (const char* sub : {"solve", "fip", "price"}) EXPECT_FALSE(fs::exists(r5() / sub)) << sub;
  for (const char* f : {"stages", "renewables", "theta_demand", "fip_convergence", "leader_payoff"})
    EXPECT_FALSE(fs::exists(r5() / "figures" / (std::string(f) + ".png"))) << f;
  const std::string html = read_text(r5() / "index.html");
  EXPECT_NE(html.find("The demand game G2 is left out"), std::string::npos);
  EXPECT_NE(html.find("utility table"), std::string::npos);
  EXPECT_EQ(html.find("Key numbers"), std::string::npos);
  EXPECT_EQ(html.find("Equilibrium per stage game"), std::string::npos);
}

TEST_F(ReportLearning, ReportsAreByteReproducible) {
  ASSERT_EQ(example5().exit_code, 0) << example5().err;
  TempDir again;
  // The page and the learning files do not depend on the figures (ReportCommand compares those).
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example5_2_users.toml")) + " --out " +
                              quote(again / "r5") + " --plotter " + quote(stub_plotter()) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"index.html", "learn/nashconv.csv", "learn/action_probabilities.csv", "learn/learn.json"})
    EXPECT_EQ(read_text(again / "r5" / f), read_text(r5() / f)) << f;
}

// The learned policy's revenue, surplus and controllable energy are the evaluation's sales
// (storage_game/evaluation_test.cpp proves those), on the page with the spread; the users'
// value counts every member of a class.
TEST_F(ReportLearning, LearnedTariffHasTheSalesOfItsEvaluation) {
  for (const fs::path& report : {r3(), r5()}) {
    const nlohmann::json indicators = nlohmann::json::parse(read_text(report / "demand_response/indicators.json"));
    const nlohmann::json learn = nlohmann::json::parse(read_text(report / "learn/learn.json"));
    const nlohmann::json& evaluation = learn["evaluation"];
    const nlohmann::json& learned = indicators["tariffs"].back();
    ASSERT_EQ(learned["tariff"], "learned") << report;
    EXPECT_EQ(learned["revenue"], evaluation["sales"]["revenue"]) << report;
    EXPECT_EQ(learned["surplus_renewable"], evaluation["sales"]["surplus"]) << report;
    EXPECT_EQ(learned["controllable_energy"], evaluation["sales"]["controllable"]) << report;
    EXPECT_EQ(learned["demand_spread"], evaluation["sales"]["spread"]) << report;
    EXPECT_GT(learned["revenue"].get<double>(), 0) << report;
    double users_value = 0;  // Σ over classes: count × a member's value
    for (std::size_t i = 0; i < learn["classes"].size(); ++i)
      users_value += learn["classes"][i]["count"].get<double>() * learn["values"][i].get<double>();
    EXPECT_NEAR(learned["users_value"].get<double>(), users_value, 1e-9 * std::abs(users_value)) << report;
    EXPECT_EQ(learned["revenue_standard_error"].is_null(), evaluation["exact"].get<bool>()) << report;
    const std::string html = read_text(report / "index.html");
    EXPECT_NE(html.find(fmt::format("exceed them by at most ½·E[Σ_t sd(D^t | path)] = {:.6g}",
                                    evaluation["sales"]["spread"].get<double>())),
              std::string::npos)
        << report;
  }
}

TEST_F(ReportLearning, BadLearnIterationsWriteNothing) {
  TempDir d;
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example5_2_users.toml")) + " --out " +
                              quote(d / "r") + " --learn-iterations 0");
  EXPECT_EQ(r.exit_code, 2);  // bad usage
  EXPECT_NE(r.err.find("--learn-iterations: value 0 is not allowed, must be ≥ 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "r"));
}

}  // namespace
}  // namespace smg::testing
