#pragma once
// A measured time series read from CSV (docs/model.md 5.2, 5.3): one timestamp column and one value
// column, chosen by name. Timestamps are ISO-8601 with a UTC offset ("2012-01-01 00:15:00-07:00",
// 'T' or ' ' between date and time, seconds optional, offset ±hh:mm, ±hhmm or Z). Each stamp is
// kept in its own local time (the offset applied), since days and hours are local notions.
// Blank values are missing; negative values are clipped to 0 and counted.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace smg {

struct TimeSeriesColumns {
  std::string time;   ///< name of the timestamp column in the header row
  std::string value;  ///< name of the value column in the header row
};

/// The rows of a CSV file, in file order (strictly increasing in time; checked).
struct TimeSeries {
  std::string source;                        ///< file name, for messages
  std::vector<std::int64_t> local_seconds;   ///< seconds since 1970-01-01 00:00 in the stamp's local time
  std::vector<std::int32_t> offset_minutes;  ///< the stamp's UTC offset (local = UTC + offset)
  std::vector<double> values;                ///< the value, clipped at 0; NaN when blank (missing)
  std::vector<std::size_t> lines;            ///< the row's line in the file (header = line 1)

  std::size_t blanks = 0;             ///< rows whose value is blank
  std::size_t clipped_negatives = 0;  ///< rows whose value was < 0 and is now 0
  double most_negative = 0;           ///< the smallest value before clipping (0 if none was negative)

  std::size_t rows() const { return values.size(); }
  /// The UTC instant of row i, seconds since the epoch.
  std::int64_t utc_seconds(std::size_t i) const { return local_seconds[i] - 60 * std::int64_t{offset_minutes[i]}; }
  /// The local calendar date of row i.
  std::chrono::local_days local_day(std::size_t i) const;
};

/// Parses CSV text. `source` names the file in messages ("data.csv:1234: ..."). Throws smg::Error
/// on a missing column, a row without enough fields, an unparsable timestamp or value, or
/// timestamps that are not strictly increasing (unsorted or duplicated).
TimeSeries parse_time_series(std::string_view text, const std::string& source, const TimeSeriesColumns& columns);

/// Reads and parses a CSV file; throws smg::Error naming the file if it cannot be read.
TimeSeries read_time_series(const std::filesystem::path& file, const TimeSeriesColumns& columns);

/// Parses one ISO-8601 timestamp with offset; false if it is not one.
bool parse_timestamp(std::string_view text, std::int64_t& local_seconds, std::int32_t& offset_minutes);

/// Parses a calendar date "YYYY-MM-DD" (checked: 2012-02-30 is rejected). Throws smg::Error(key, ...).
std::chrono::year_month_day parse_date(std::string_view text, const std::string& key);

/// "2012-01-05".
std::string format_date(std::chrono::year_month_day date);

}  // namespace smg
