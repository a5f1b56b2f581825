#include "smg/renewables/time_series.hpp"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

const TimeSeriesColumns kColumns{"measured_on", "ac_power_2"};

/// The message of the smg::Error that `f` throws ("" if none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TimeSeries, ReadsColumnsByNameKeepsLocalTimeAndCountsBlanksAndNegatives) {
  // Columns in another order plus an extra one; a blank line; CRLF line ends.
  const std::string text =
      "id,ac_power_2,measured_on\r\n"
      "1,-0.5,2012-01-01 23:30:00-07:00\r\n"
      "\r\n"
      "2,,2012-01-01 23:45:00-07:00\r\n"
      "3,12.5,2012-01-02T00:00-07:00\r\n"
      "4,\"-2\",2012-01-02 07:15:00Z\r\n";
  const TimeSeries s = parse_time_series(text, "x.csv", kColumns);
  ASSERT_EQ(s.rows(), 4u);
  EXPECT_EQ(s.blanks, 1u);
  EXPECT_EQ(s.clipped_negatives, 2u);
  EXPECT_DOUBLE_EQ(s.most_negative, -2.0);
  EXPECT_EQ(s.values[0], 0.0);
  EXPECT_TRUE(std::isnan(s.values[1]));
  EXPECT_EQ(s.values[2], 12.5);
  EXPECT_EQ(s.values[3], 0.0);
  EXPECT_EQ(s.lines[0], 2u);
  EXPECT_EQ(s.lines[1], 4u);  // line 3 is blank
  EXPECT_EQ(s.lines[3], 6u);
  // 2012-01-01 is day 15340 since 1970-01-01; 23:30 local is 06:30 UTC the next day.
  EXPECT_EQ(s.local_day(0).time_since_epoch().count(), 15340);
  EXPECT_EQ(s.local_seconds[0], 15340LL * 86400 + 23 * 3600 + 30 * 60);
  EXPECT_EQ(s.offset_minutes[0], -420);
  EXPECT_EQ(s.utc_seconds(0), 15341LL * 86400 + 6 * 3600 + 30 * 60);
  EXPECT_EQ(s.local_day(2).time_since_epoch().count(), 15341);
  EXPECT_EQ(s.offset_minutes[3], 0);
}

TEST(TimeSeries, TimestampForms) {
  std::int64_t local = 0;
  std::int32_t offset = 0;
  ASSERT_TRUE(parse_timestamp("2012-03-04 05:06:07+05:30", local, offset));
  EXPECT_EQ(offset, 330);
  EXPECT_EQ(local % 86400, 5 * 3600 + 6 * 60 + 7);
  ASSERT_TRUE(parse_timestamp("2012-03-04T05:06:07-0700", local, offset));
  EXPECT_EQ(offset, -420);
  ASSERT_TRUE(parse_timestamp("2012-03-04T05:06Z", local, offset));
  EXPECT_EQ(offset, 0);
  EXPECT_EQ(local % 86400, 5 * 3600 + 6 * 60);
  for (const char* bad :
       {"2012-13-01 00:00:00-07:00", "2012-02-30 00:00:00-07:00", "2012-01-01 25:00:00-07:00", "2012-01-01 00:00:00",
        "2012/01/01 00:00:00-07:00", "2012-01-01 00:00:00-07:00 x", "", "yesterday",
        // fuzz_time_series: a non-digit in the seconds made date's %S round a NaN (UBSan).
        "2012-01-41 00:00:\xb0"
        "0-07:00",
        "2012-01-01 00:00:0.-07:00", "2012-01-01 0a:00:00Z", "2012-0x-01 00:00Z"})
    EXPECT_FALSE(parse_timestamp(bad, local, offset)) << bad;
}

// UBSan found undefined behaviour in date's %z on "-:00": offsets are parsed by hand.
TEST(TimeSeries, MalformedUtcOffsetsAreRefused) {
  std::int64_t local = 0;
  std::int32_t offset = 0;
  for (const char* bad :
       {"2012-01-01 00:00:00-:00", "2012-01-01 00:00:00+7:00", "2012-01-01 00:00:00+07:0", "2012-01-01 00:00:00+07:60",
        "2012-01-01 00:00:00+19:00", "2012-01-01 00:00:00+07:00Z", "2012-01-01 00:00:00--7:00", "2012-01-01 00:00-",
        "2012-01-01 00:00:00+0x:00", "2012-01-01 00:00:00+07-00", "2012-01-01 00:00ZZ", "2012-01-01 00:00:0"})
    EXPECT_FALSE(parse_timestamp(bad, local, offset)) << bad;
  ASSERT_TRUE(parse_timestamp("2012-01-01 00:00:00-18:00", local, offset));
  EXPECT_EQ(offset, -1080);
  ASSERT_TRUE(parse_timestamp("2012-01-01 10:20+0545", local, offset));
  EXPECT_EQ(offset, 345);
  EXPECT_EQ(local % 86400, 10 * 3600 + 20 * 60);
  EXPECT_EQ(error_of([&] {
              parse_time_series("t,v\n2012-01-01 00:00:00-:00,1\n", "d.csv", {"t", "v"});
            }),
            "d.csv:2: timestamp \"2012-01-01 00:00:00-:00\" is not ISO-8601 with a UTC offset (like \"2012-01-01 "
            "00:15:00-07:00\")");
}

TEST(TimeSeries, LongLinesAreRefusedNamingTheLine) {
  const std::string text = "t,v\n2012-01-01 00:00:00-07:00,1\n2012-01-01 00:15:00-07:00," + std::string(70000, '1');
  EXPECT_EQ(error_of([&] {
              parse_time_series(text, "d.csv", {"t", "v"});
            }),
            "d.csv:3: the line is 70026 characters long, more than the limit of 65536 for a CSV file");
}

TEST(TimeSeries, BadInputsNameTheFileAndLine) {
  const std::string head = "measured_on,ac_power_2\n";
  EXPECT_EQ(error_of([&] { parse_time_series(head + "2012-13-01 00:00:00-07:00,1\n", "d.csv", kColumns); }),
            "d.csv:2: timestamp \"2012-13-01 00:00:00-07:00\" is not ISO-8601 with a UTC offset (like \"2012-01-01 "
            "00:15:00-07:00\")");
  EXPECT_NE(error_of([&] {
              parse_time_series("time,ac_power_2\n2012-01-01 00:00:00-07:00,1\n", "d.csv", kColumns);
            }).find("d.csv:1: no column named \"measured_on\""),
            std::string::npos);
  const std::string unsorted = error_of([&] {
    parse_time_series(head + "2012-01-01 00:15:00-07:00,1\n2012-01-01 00:00:00-07:00,1\n", "d.csv", kColumns);
  });
  EXPECT_NE(unsorted.find("d.csv:3:"), std::string::npos) << unsorted;
  EXPECT_NE(unsorted.find("earlier than the one on line 2"), std::string::npos) << unsorted;
  // The same instant written with another offset is a duplicate.
  const std::string duplicate = error_of([&] {
    parse_time_series(head + "2012-01-01 00:00:00-07:00,1\n2012-01-01 07:00:00+00:00,1\n", "d.csv", kColumns);
  });
  EXPECT_NE(duplicate.find("d.csv:3:"), std::string::npos) << duplicate;
  EXPECT_NE(duplicate.find("repeats"), std::string::npos) << duplicate;
  EXPECT_NE(error_of([&] {
              parse_time_series(head + "2012-01-01 00:00:00-07:00,abc\n", "d.csv", kColumns);
            }).find("d.csv:2: value \"abc\""),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { parse_time_series(head + "2012-01-01 00:00:00-07:00\n", "d.csv", kColumns); }).find("d.csv:2:"),
      std::string::npos);
  EXPECT_NE(error_of([&] { parse_time_series(head + "\"2012-01-01,1\n", "d.csv", kColumns); }).find("not valid CSV"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_time_series(head, "d.csv", kColumns); }).find("no data rows"), std::string::npos);
  EXPECT_NE(error_of([&] { read_time_series("/nonexistent/x.csv", kColumns); }).find("/nonexistent/x.csv: cannot open"),
            std::string::npos);
}

// Issue 25.5 and 25.6: a duplicated column name used the first column without a word; a row
// with more fields than the header was accepted; a UTF-8 byte-order mark (Excel's "CSV UTF-8")
// made the first column's name differ invisibly.
TEST(TimeSeries, DuplicateColumnsAndLongRowsAreRefusedAndAByteOrderMarkIsAccepted) {
  const std::string dup = error_of(
      [] { parse_time_series("measured_on,ac_power_2,ac_power_2\n2012-01-01 00:00:00Z,1,2\n", "x.csv", kColumns); });
  EXPECT_EQ(dup,
            "x.csv:1: the header names column \"ac_power_2\" twice (columns 2 and 3); the value column must be one "
            "column: rename or remove the other");
  const std::string time_dup = error_of(
      [] { parse_time_series("measured_on,measured_on,ac_power_2\n2012-01-01 00:00:00Z,x,2\n", "x.csv", kColumns); });
  EXPECT_NE(time_dup.find("names column \"measured_on\" twice (columns 1 and 2); the time column"), std::string::npos)
      << time_dup;
  const std::string wide = error_of([] {
    parse_time_series("measured_on,ac_power_2\n2012-01-01 00:00:00Z,1\n2012-01-01 00:15:00Z,1,5\n", "x.csv", kColumns);
  });
  EXPECT_NE(wide.find("x.csv:3: the row has 3 fields, the header has 2"), std::string::npos) << wide;
  const TimeSeries bom =
      parse_time_series("\xEF\xBB\xBFmeasured_on,ac_power_2\r\n2012-01-01 00:00:00Z,1.5\r\n", "x.csv", kColumns);
  ASSERT_EQ(bom.rows(), 1u);
  EXPECT_EQ(bom.values[0], 1.5);
}

TEST(TimeSeries, ParseDateRejectsImpossibleDates) {
  EXPECT_EQ(format_date(parse_date("2012-02-29", "from")), "2012-02-29");
  EXPECT_NE(error_of([] { parse_date("2011-02-29", "from"); }).find("is not a date"), std::string::npos);
  EXPECT_NE(error_of([] { parse_date("2011-1-5x", "from"); }).find("is not a date"), std::string::npos);
}

TEST(TimeSeries, ShippedPvdaqFileMatchesSourceMd) {
  const std::string file = smg::testing::source_path("data/pvdaq/pvdaq_system50_ac_power.csv");
  const TimeSeries s = read_time_series(file, kColumns);
  // Every row read: as many as the file has non-empty lines after the header.
  std::ifstream in(file);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty();
  EXPECT_EQ(s.rows(), lines - 1);
  EXPECT_EQ(s.rows(), 63169u);                 // SOURCE.md
  EXPECT_EQ(s.blanks, 2279u);                  // SOURCE.md
  EXPECT_EQ(s.clipped_negatives, 27876u);      // SOURCE.md
  EXPECT_NEAR(s.most_negative, -2.07, 0.005);  // "down to −2.07 W"
  for (std::int32_t offset : s.offset_minutes) ASSERT_EQ(offset, -420);
  EXPECT_EQ(format_date(std::chrono::year_month_day(std::chrono::sys_days(s.local_day(0).time_since_epoch()))),
            "2011-04-15");
}

}  // namespace
}  // namespace smg
