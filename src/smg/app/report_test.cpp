#include "smg/app/report.hpp"

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/time_of_use_pricing.hpp"
#include "smg/util/error.hpp"

namespace smg::app {
namespace {

Scenario example(const char* name) { return load_scenario(testing::source_path(std::string("scenarios/") + name)); }

/// The refusal of `settings` by plan_report on `scenario`: its key and message.
std::string refusal(const Scenario& scenario, const ReportSettings& settings) {
  try {
    (void)plan_report(scenario, settings);
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "compare_blocks");
    return e.what();
  }
  ADD_FAILURE() << "plan_report accepted compare_blocks";
  return "";
}

TEST(ReportCompareBlocks, AreRefusedWhereTheReportDrawsNoTimeOfUseTariffOrWhenTheyDoNotCoverTheStages) {
  ReportSettings settings;
  settings.compare_blocks = "1-3,4-7";
  // The storage game with leader costs (its batteries do not lift to G2): no time-of-use comparison.
  EXPECT_NE(refusal(example("value_of_storage.toml"), settings).find("is not G2"), std::string::npos);
  // G2 without [leader] costs (example 3 has none).
  EXPECT_NE(refusal(example("example3_3_users.toml"), settings).find("no [leader] section"), std::string::npos);
  // Example 2 has 7 stages: blocks that leave stage 7 out, or overlap, are refused.
  const Scenario e2 = example("example2_50_users.toml");
  for (const char* bad : {"1-3,4-6", "1-4,4-7", "x"}) {
    settings.compare_blocks = bad;
    EXPECT_FALSE(refusal(e2, settings).empty()) << bad;
  }
  settings.compare_blocks = "1-3,4-7";
  EXPECT_NO_THROW((void)plan_report(e2, settings));
}

TEST(ReportCompareBlocks, SetTheBlocksOfTheReportsTimeOfUseTariffAndFinerBlocksEarnAtLeastAsMuch) {
  const Scenario s = example("example2_50_users.toml");
  ReportSettings settings;
  settings.fip_max_users = 0;  // the comparison only
  settings.compare_blocks = "1-3,4-7";
  const ReportResults two = run_report(s, settings);
  ASSERT_TRUE(two.time_of_use_best && two.time_of_use_best->optimum);
  const std::vector<TariffBlock>& b = two.time_of_use_best->optimum->blocks;
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(tariff_blocks_text(b), "1-3,4-7");
  EXPECT_NE(two.time_of_use_best->label.find("stages 1-3"), std::string::npos) << two.time_of_use_best->label;

  // One block per stage contains every two-block tariff: its supremum is at least as high,
  // and so is the one-block (flat) tariff's below the two blocks'.
  settings.compare_blocks = "1,2,3,4,5,6,7";
  const ReportResults seven = run_report(s, settings);
  settings.compare_blocks = "1-7";
  const ReportResults one = run_report(s, settings);
  ASSERT_TRUE(seven.time_of_use_best && one.time_of_use_best);
  const double u1 = one.time_of_use_best->optimum->supremum, u2 = two.time_of_use_best->optimum->supremum,
               u7 = seven.time_of_use_best->optimum->supremum;
  EXPECT_EQ(seven.time_of_use_best->optimum->blocks.size(), 7u);
  EXPECT_LE(u1, u2 + 1e-9 * std::max(1.0, std::abs(u2)));
  EXPECT_LE(u2, u7 + 1e-9 * std::max(1.0, std::abs(u7)));
  EXPECT_LT(u1, u7);  // hourly prices earn strictly more than one flat price on example 2
}

}  // namespace
}  // namespace smg::app
