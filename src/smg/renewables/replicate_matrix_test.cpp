#include "smg/renewables/replicate_matrix.hpp"

#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

const TimeSeriesColumns kColumns{"t", "w"};

/// A CSV with `per_hour` rows an hour (−07:00 offset) for each day given with 24 hourly powers in W.
std::string csv(const std::vector<std::pair<std::string, std::vector<double>>>& days, int per_hour = 1) {
  std::string out = "t,w\n";
  for (const auto& [date, watts] : days)
    for (int h = 0; h < 24; ++h)
      for (int k = 0; k < per_hour; ++k)
        out += fmt::format("{} {:02}:{:02}:00-07:00,{}\n", date, h, k * 60 / per_hour, watts[h]);
  return out;
}

std::vector<double> constant(double w) { return std::vector<double>(24, w); }

TEST(ReplicateMatrix, MonthDaysSumsDailyEnergyInKwhTimesScale) {
  // Hourly rows: P W for 24 h is 0.024·P kWh.
  const TimeSeries s = parse_time_series(csv({{"2012-01-01", constant(500)},
                                              {"2012-01-02", constant(1000)},
                                              {"2012-02-01", constant(700)},
                                              {"2012-02-02", constant(1000)}}),
                                         "m.csv", kColumns);
  AggregationOptions o;
  o.days = 2;
  o.scale = 10;
  const ReplicateMatrix m = aggregate_replicates(s, o);
  ASSERT_EQ(m.replicates(), 2);
  ASSERT_EQ(m.stages(), 2);
  EXPECT_EQ(m.replicate_labels, (std::vector<std::string>{"2012-01", "2012-02"}));
  EXPECT_NEAR(m.values[0][0], 120, 1e-9);
  EXPECT_NEAR(m.values[0][1], 240, 1e-9);
  EXPECT_NEAR(m.values[1][0], 168, 1e-9);
  EXPECT_NEAR(m.values[1][1], 240, 1e-9);
  EXPECT_TRUE(m.skipped.empty());
  EXPECT_EQ(m.step_minutes, 60);
}

// Issue 25.6: a huge `scale` overflowed the energies and the chain was then refused with
// "choose ... a larger `scale`", the opposite fix. Now `scale` is named with "smaller".
TEST(ReplicateMatrix, AScaleThatOverflowsTheEnergiesIsNamed) {
  const TimeSeries s =
      parse_time_series(csv({{"2012-01-01", constant(500)}, {"2012-02-01", constant(700)}}), "m.csv", kColumns);
  AggregationOptions o;
  o.days = 1;
  o.scale = 1e306;
  try {
    aggregate_replicates(s, o);
    ADD_FAILURE() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "scale");
    EXPECT_NE(std::string(e.what()).find("value 1e+306 makes a replicate's energy"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("give a smaller scale"), std::string::npos) << e.what();
  }
}

TEST(ReplicateMatrix, DayHoursUsesLocalHoursOfQuarterHourRows) {
  // 15-minute rows at 1000, 2000, 3000, 4000 W in hour h: 0.25 h × 10000 W = 2.5 kWh.
  std::string text = "t,w\n";
  for (int h = 0; h < 24; ++h)
    for (int k = 0; k < 4; ++k)
      text += fmt::format("2012-03-05 {:02}:{:02}:00-07:00,{}\n", h, 15 * k, h == 12 ? 1000 * (k + 1) : 0);
  const TimeSeries s = parse_time_series(text, "h.csv", kColumns);
  AggregationOptions o;
  o.layout = ReplicateLayout::DayHours;
  const ReplicateMatrix m = aggregate_replicates(s, o);
  ASSERT_EQ(m.replicates(), 1);
  ASSERT_EQ(m.stages(), 24);
  EXPECT_EQ(m.stage_labels[12], "12:00");
  for (int h = 0; h < 24; ++h) EXPECT_NEAR(m.values[0][h], h == 12 ? 2.5 : 0.0, 1e-12) << h;
}

TEST(ReplicateMatrix, IncompleteDaysAreSkippedAndReportedOrAnError) {
  std::vector<double> gap = constant(100);
  std::string text = csv({{"2012-01-01", constant(100)},
                          {"2012-01-02", constant(100)},
                          {"2012-02-01", constant(100)},
                          {"2012-02-02", gap},
                          {"2012-03-01", constant(100)},
                          {"2012-03-02", constant(100)}});
  // Blank the 05:00 value of 2012-02-02.
  const std::string row = "2012-02-02 05:00:00-07:00,100\n";
  text.replace(text.find(row), row.size(), "2012-02-02 05:00:00-07:00,\n");
  const TimeSeries s = parse_time_series(text, "g.csv", kColumns);
  AggregationOptions o;
  o.days = 2;
  const ReplicateMatrix m = aggregate_replicates(s, o);
  EXPECT_EQ(m.replicate_labels, (std::vector<std::string>{"2012-01", "2012-03"}));
  ASSERT_EQ(m.skipped.size(), 1u);
  EXPECT_EQ(m.skipped[0].label, "2012-02");
  EXPECT_EQ(m.skipped[0].reason, "2012-02-02 has 23 of 24 values");

  o.layout = ReplicateLayout::DayHours;
  const ReplicateMatrix h = aggregate_replicates(s, o);
  EXPECT_EQ(h.replicates(), 5);
  ASSERT_EQ(h.skipped.size(), 1u);
  EXPECT_EQ(h.skipped[0].label, "2012-02-02");

  o.incomplete = IncompleteRule::Error;
  try {
    aggregate_replicates(s, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("g.csv:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2012-02-02 has 23 of 24 values"), std::string::npos) << e.what();
  }
}

TEST(ReplicateMatrix, DateRangeWithNoDataIsAnError) {
  const TimeSeries s =
      parse_time_series(csv({{"2012-01-01", constant(1)}, {"2012-01-02", constant(1)}}), "r.csv", kColumns);
  AggregationOptions o;
  o.from = parse_date("2013-01-01", "from");
  o.to = parse_date("2013-06-30", "to");
  try {
    aggregate_replicates(s, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "r.csv: no data in the date range 2013-01-01..2013-06-30; the series covers 2012-01-01..2012-01-02");
  }
  o.from = parse_date("2012-02-01", "from");
  o.to = parse_date("2012-01-01", "to");
  EXPECT_THROW(aggregate_replicates(s, o), Error);
}

// Days without a row are skipped as runs: a date range reaching millennia beyond the series
// (a fuzzed `--to 7239-05-20` took seconds and hundreds of MB, a day at a time) costs nothing,
// and a single such day reads as before.
TEST(ReplicateMatrix, DaysWithoutRowsAreSkippedAsRuns) {
  const TimeSeries s = parse_time_series(
      csv({{"2012-01-01", constant(1)}, {"2012-01-03", constant(1)}, {"2012-01-07", constant(1)}}), "r.csv", kColumns);
  AggregationOptions o;
  o.layout = ReplicateLayout::DayHours;
  o.from = parse_date("2011-12-30", "from");
  o.to = parse_date("9999-12-31", "to");
  const ReplicateMatrix h = aggregate_replicates(s, o);
  EXPECT_EQ(h.replicate_labels, (std::vector<std::string>{"2012-01-01", "2012-01-03", "2012-01-07"}));
  ASSERT_EQ(h.skipped.size(), 4u);
  EXPECT_EQ(h.skipped[0].label, "2011-12-30..2011-12-31");
  EXPECT_EQ(h.skipped[0].reason, "2011-12-30..2011-12-31: no rows (2 days; the series covers 2012-01-01..2012-01-07)");
  EXPECT_EQ(h.skipped[1].label, "2012-01-02");
  EXPECT_EQ(h.skipped[1].reason, "2012-01-02 has 0 of 24 values");
  EXPECT_EQ(h.skipped[2].label, "2012-01-04..2012-01-06");
  EXPECT_EQ(h.skipped[3].label, "2012-01-08..9999-12-31");
  EXPECT_EQ(h.skipped[3].reason,
            "2012-01-08..9999-12-31: no rows (2917550 days; the series covers 2012-01-01..2012-01-07)");

  o.layout = ReplicateLayout::MonthDays;
  o.days = 1;
  o.from = parse_date("2011-10-01", "from");
  const ReplicateMatrix m = aggregate_replicates(s, o);
  EXPECT_EQ(m.replicate_labels, (std::vector<std::string>{"2012-01"}));
  ASSERT_EQ(m.skipped.size(), 2u);
  EXPECT_EQ(m.skipped[0].label, "2011-10..2011-12");
  EXPECT_EQ(m.skipped[0].reason,
            "2011-10..2011-12: no rows in days 1..1 (3 months; the series covers 2012-01-01..2012-01-07)");
  EXPECT_EQ(m.skipped[1].label, "2012-02..9999-12");

  // With incomplete = error the first day without a row is the error, as before.
  o.layout = ReplicateLayout::DayHours;
  o.incomplete = IncompleteRule::Error;
  try {
    aggregate_replicates(s, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("r.csv: 2011-10-01 has 0 of 24 values"), std::string::npos) << e.what();
  }
}

TEST(ReplicateMatrix, ShippedFileFirstWeeksOfJanuaryToJuneAreComplete) {
  const TimeSeries s = read_time_series(smg::testing::source_path("data/pvdaq/pvdaq_system50_ac_power.csv"),
                                        {"measured_on", "ac_power_2"});
  AggregationOptions o;
  o.from = parse_date("2012-01-01", "from");
  o.to = parse_date("2012-06-30", "to");
  o.incomplete = IncompleteRule::Error;  // throws if any of the 42 days is incomplete
  const ReplicateMatrix m = aggregate_replicates(s, o);
  EXPECT_EQ(m.replicates(), 6);
  EXPECT_EQ(m.stages(), 7);
  EXPECT_TRUE(m.skipped.empty());
  EXPECT_EQ(m.step_minutes, 15);
  // SOURCE.md: daily energies from about 0.2 to 22 kWh.
  for (const auto& row : m.values)
    for (double v : row) EXPECT_TRUE(v > 0.1 && v < 23) << v;
  o.layout = ReplicateLayout::DayHours;
  o.days = 7;
  const ReplicateMatrix h = aggregate_replicates(s, o);
  EXPECT_EQ(h.replicates(), 42);
  EXPECT_EQ(h.stages(), 24);
  // The whole range has the April gap (2012-04-17..30) among its skipped days.
  o.days.reset();
  o.incomplete = IncompleteRule::Skip;
  const ReplicateMatrix all = aggregate_replicates(s, o);
  int april_gap = 0;
  for (const SkippedItem& k : all.skipped) april_gap += k.label >= "2012-04-17" && k.label <= "2012-04-30";
  EXPECT_EQ(april_gap, 14);
}

}  // namespace
}  // namespace smg
