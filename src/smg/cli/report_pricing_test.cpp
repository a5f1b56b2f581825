// smg report on a priced storage game (issue 8 §3): the pricing grid against G1 for the
// scenario's users and for the same users without batteries, their files as smg price writes
// them, the figures, the page's value of storage and the indicators at the best prices.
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
using nlohmann::json;

const char* const kScenario = "tests/data/example5_priced.toml";

/// One report of Example 5 with leader costs and a 3 × 3 grid for the whole suite (under ctest
/// the fixture example5_priced of CMakeLists.txt).
struct Example5PricedReport {
  static constexpr const char* name = "example5_priced";
  static std::vector<std::string> args() { return {"report", source_path(kScenario), "--quiet"}; }
};
class ReportPricing : public SharedReportSuite<Example5PricedReport> {};

const std::vector<std::string> kPriceFiles = {"price.json", "grid.csv", "policy.json"};
const std::vector<std::string> kPricingFigures = {"figures/leader_payoff", "figures/compare_leader_payoff",
                                                  "figures/value_of_storage"};

TEST_F(ReportPricing, PricesBothPopulationsAndDrawsThem) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  for (const char* folder : {"price", "price_without_storage"})
    for (const std::string& f : kPriceFiles) EXPECT_TRUE(fs::is_regular_file(report() / folder / f)) << folder << f;
  const std::string html = read_text(report() / "index.html");
  const std::vector<std::string> refs = references(html);
  const std::set<std::string> seen(refs.begin(), refs.end());
  for (const std::string& r : refs) EXPECT_TRUE(fs::is_regular_file(report() / r)) << r << " does not exist";
  for (const std::string& f : kPricingFigures) {
    expect_printable_png(report() / (f + ".png"));
    expect_svg(report() / (f + ".svg"));
    EXPECT_TRUE(seen.count(f + ".png")) << f << " is not shown on the page";
  }
  for (const char* folder : {"price/", "price_without_storage/"})
    for (const std::string& f : kPriceFiles) EXPECT_TRUE(seen.count(folder + f)) << folder << f << " is not listed";
}

// The report's price folders are those of `smg price` and `smg price --without-storage`.
TEST_F(ReportPricing, ItsPriceFoldersAreThoseOfSmgPrice) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  TempDir dir;
  for (const auto& [folder, flags] :
       {std::pair{"price", ""}, std::pair{"price_without_storage", " --without-storage"}}) {
    const CliResult r =
        run_smg(fmt::format("price {}{} --quiet --out {}", quote(source_path(kScenario)), flags, quote(dir / folder)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const std::string& f : kPriceFiles)
      EXPECT_EQ(read_text(report() / folder / f), read_text(dir / folder / f)) << folder << "/" << f;
  }
}

// Without storage is the scenario written with bmax = 0: the same grid, best point and policy
// (the metadata and the name aside).
TEST_F(ReportPricing, WithoutStorageIsTheScenarioWrittenWithoutBatteries) {
  TempDir dir;
  std::string text = read_text(source_path(kScenario));
  const std::string battery = "bmax = 1 ";
  ASSERT_NE(text.find(battery), std::string::npos);
  text.replace(text.find(battery), battery.size(), "bmax = 0 ");
  write_text(dir / "no_batteries.toml", text);
  const CliResult a = run_smg(fmt::format("price {} --without-storage --quiet --format json --out {}",
                                          quote(source_path(kScenario)), quote(dir / "a")));
  const CliResult b = run_smg(
      fmt::format("price {} --quiet --format json --out {}", quote(dir / "no_batteries.toml"), quote(dir / "b")));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(read_text(dir / "a/grid.csv"), read_text(dir / "b/grid.csv"));
  json ja = json::parse(a.out), jb = json::parse(b.out);
  EXPECT_EQ(ja["metadata"]["options"]["without_storage"], true);
  EXPECT_FALSE(jb["metadata"]["options"].contains("without_storage"));
  EXPECT_EQ(ja["scenario"], jb["scenario"].get<std::string>() + " (without storage)");
  for (json* j : {&ja, &jb}) j->erase("metadata"), j->erase("scenario");
  EXPECT_EQ(ja, jb);
  // The policies are over the same states (no storage level but 0).
  json pa = json::parse(read_text(dir / "a/policy.json")), pb = json::parse(read_text(dir / "b/policy.json"));
  for (json* j : {&pa, &pb}) j->erase("metadata");
  EXPECT_EQ(pa, pb);
  // Asking for it where nobody has a battery is refused, naming the file; nothing is written.
  const CliResult refused = run_smg(
      fmt::format("price {} --without-storage --quiet --out {}", quote(dir / "no_batteries.toml"), quote(dir / "c")));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("no_batteries.toml: users: no group has a battery"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "c"));
}

TEST_F(ReportPricing, PageSaysWhatTheBatteriesAreWorthAtEachOnesBestPrices) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const json with = json::parse(read_text(report() / "price/price.json"));
  const json without = json::parse(read_text(report() / "price_without_storage/price.json"));
  const double u_with = with["best"]["leader_payoff"].get<double>();
  const double u_without = without["best"]["leader_payoff"].get<double>();
  // U over the grid, recomputed from grid.csv: the best is the largest of each.
  for (const auto& [folder, best] : {std::pair{"price", u_with}, std::pair{"price_without_storage", u_without}}) {
    const auto rows = read_csv(report() / folder / "grid.csv");
    ASSERT_EQ(rows.size(), 10u) << folder;  // header + 3 × 3
    double largest = -1e300;
    for (std::size_t k = 1; k < rows.size(); ++k) largest = std::max(largest, std::stod(rows[k][2]));
    EXPECT_EQ(largest, best) << folder;
  }
  const std::string html = read_text(report() / "index.html");
  EXPECT_NE(html.find("The leader's prices against the storage game"), std::string::npos);
  EXPECT_NE(html.find(fmt::format("The batteries are worth {:.6g} (money, units of the scenario) to the leader",
                                  u_with - u_without)),
            std::string::npos)
      << html;
  for (const json* doc : {&with, &without})
    EXPECT_NE(html.find(fmt::format("<td>α = {:g}, β = {:g}</td>", (*doc)["best"]["alpha"].get<double>(),
                                    (*doc)["best"]["beta"].get<double>())),
              std::string::npos);
  // U grows with α and β on this grid: the best point is on the edge, and the page warns.
  EXPECT_NE(html.find("The best point of the pricing grid lies on its edge"), std::string::npos);
  // The bound's row beside the NashConv rows: the history tree certifies both answers here (a
  // small tree), so smg price's --bound auto did not bound them, and the page says why.
  EXPECT_NE(html.find("<tr><th>NashConv bound by information relaxation at the best prices, per user / summed over "
                      "users (money, units of the scenario)</th><td>– (not computed: the NashConv above is a "
                      "certificate)</td>"),
            std::string::npos)
      << html;
  for (const json* doc : {&with, &without}) EXPECT_FALSE((*doc)["best"].contains("nashconv_bound"));
}

// The demand-response table has the learned policies at both best prices, with their U.
TEST_F(ReportPricing, IndicatorsAtBothBestPrices) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const json indicators = json::parse(read_text(report() / "demand_response/indicators.json"));
  std::map<std::string, json> by;
  for (const json& t : indicators["tariffs"]) by[t["tariff"].get<std::string>()] = t;
  ASSERT_TRUE(by.count("learned_best") && by.count("learned_best_without_storage")) << indicators.dump(1);
  for (const auto& [tariff, folder] :
       {std::pair{"learned_best", "price"}, std::pair{"learned_best_without_storage", "price_without_storage"}}) {
    const json price = json::parse(read_text(report() / folder / "price.json"));
    EXPECT_NEAR(by[tariff]["leader_payoff"].get<double>(), price["best"]["leader_payoff"].get<double>(), 1e-12)
        << tariff;
    // Σ_t E[D^t] of the indicators against the expected stages of price.json.
    double energy = 0;
    for (const json& s : price["best"]["stages"])
      energy += s["probability"].get<double>() * s["total_demand"].get<double>();
    EXPECT_NEAR(by[tariff]["energy"].get<double>(), energy, 1e-12) << tariff;
  }
}

TEST(ReportPricingOptions, NoStorageComparisonLeavesItOutAndSaysSo) {
  TempDir dir;
  const CliResult r = run_smg(fmt::format("report {} --no-storage-comparison --plotter {} --quiet --out {}",
                                          quote(source_path(kScenario)), quote(stub_plotter()), quote(dir / "r")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "r/price/price.json"));
  EXPECT_FALSE(fs::exists(dir / "r/price_without_storage"));
  EXPECT_NE(read_text(dir / "r/index.html")
                .find("The value of storage (the same grid without the batteries) is left "
                      "out: --no-storage-comparison."),
            std::string::npos);
}

}  // namespace
}  // namespace smg::testing
