#include "smg/renewables/time_series.hpp"

#include <csv.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>

#include <date/date.h>
#include <fmt/format.h>

#include "smg/util/error.hpp"
#include "smg/util/text_file.hpp"

namespace smg {
namespace {

// Input limits: a year of 1-minute data is about 25 MB with lines of 40 characters.
constexpr std::uint64_t kMaxCsvBytes = std::uint64_t{1} << 30;
constexpr std::size_t kMaxCsvLine = std::size_t{1} << 16;
// What the series takes per byte of CSV: 28 bytes a row (time, offset, value, line), up to twice
// that as its vectors grow, for rows of at least 21 bytes ("2012-01-01T00:00Z,1\r\n"), measured
// by peak RSS (bench/README.md "Memory of large results"); checked before the text is read.
constexpr ParseCost kCsvParseCost{"CSV file", 3, "use a shorter series (fewer rows) or a larger memory limit"};

/// What libcsv's callbacks fill: the current record's fields and the line it started on.
struct CsvState {
  std::string_view source;
  const TimeSeriesColumns* columns = nullptr;
  TimeSeries* series = nullptr;

  std::vector<std::string> fields;  // the current record
  std::size_t line = 1;             // the line the current record starts on
  std::size_t next_line = 1;        // the line after the last complete record
  bool header_done = false;
  std::size_t time_index = 0, value_index = 0, header_width = 0;
  std::exception_ptr failure;  // the first error; thrown once libcsv has returned

  [[noreturn]] void fail(const std::string& what) const { throw Error(fmt::format("{}:{}: {}", source, line, what)); }

  void header() {
    header_width = fields.size();
    auto find = [&](const std::string& name, const char* role) {
      for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i] == name) {
          // A second column of that name would be ignored without a word: refuse it.
          for (std::size_t j = i + 1; j < fields.size(); ++j)
            if (fields[j] == name)
              fail(
                  fmt::format("the header names column \"{}\" twice (columns {} and {}); the {} column must be one "
                              "column: rename or remove the other",
                              name, i + 1, j + 1, role));
          return i;
        }
      std::string names;
      for (const std::string& f : fields) names += (names.empty() ? "\"" : ", \"") + f + "\"";
      fail(fmt::format("no column named \"{}\" (the {} column); the header has {}", name, role, names));
    };
    time_index = find(columns->time, "time");
    value_index = find(columns->value, "value");
    header_done = true;
  }

  void record() {
    TimeSeries& s = *series;
    if (fields.size() > header_width)
      fail(
          fmt::format("the row has {} fields, the header has {}; a row may not have more fields than the header "
                      "names (a comma too many, or a value with a comma that needs quotes)",
                      fields.size(), header_width));
    if (fields.size() <= std::max(time_index, value_index))
      fail(fmt::format("the row has {} field{}, the header has {}; the {} column is missing", fields.size(),
                       fields.size() == 1 ? "" : "s", header_width,
                       fields.size() <= time_index ? columns->time : columns->value));
    std::int64_t local = 0;
    std::int32_t offset = 0;
    const std::string& stamp = fields[time_index];
    if (!parse_timestamp(stamp, local, offset))
      fail(fmt::format("timestamp \"{}\" is not ISO-8601 with a UTC offset (like \"2012-01-01 00:15:00-07:00\")",
                       stamp));
    if (!s.values.empty()) {
      const std::int64_t previous = s.utc_seconds(s.rows() - 1);
      const std::int64_t now = local - 60 * std::int64_t{offset};
      if (now == previous)
        fail(fmt::format("timestamp \"{}\" repeats the one on line {}; timestamps must be unique", stamp,
                         s.lines.back()));
      if (now < previous)
        fail(fmt::format("timestamp \"{}\" is earlier than the one on line {}; rows must be sorted by time", stamp,
                         s.lines.back()));
    }
    const std::string& text = fields[value_index];
    double value = std::numeric_limits<double>::quiet_NaN();
    if (text.empty()) {
      ++s.blanks;
    } else {
      const char* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, value);
      if (ec != std::errc() || ptr != end || !std::isfinite(value))
        fail(fmt::format("value \"{}\" in column \"{}\" is not a finite number (leave it blank if it is missing)", text,
                         columns->value));
      if (value < 0) {
        ++s.clipped_negatives;
        s.most_negative = std::min(s.most_negative, value);
        value = 0;
      }
    }
    s.local_seconds.push_back(local);
    s.offset_minutes.push_back(offset);
    s.values.push_back(value);
    s.lines.push_back(line);
  }
};

// libcsv is C: exceptions must not unwind through it, so the callbacks catch and store them.
void on_field(void* data, std::size_t length, void* user) {
  auto& state = *static_cast<CsvState*>(user);
  if (state.failure) return;
  std::string& field = state.fields.emplace_back(static_cast<const char*>(data), length);
  // A quoted field may span lines; keep the line count right.
  for (char c : field) state.next_line += c == '\n';
}

void on_record(int terminator, void* user) {
  auto& state = *static_cast<CsvState*>(user);
  // With CSV_REPALL_NL every unquoted line end arrives here; an empty line has no fields.
  if (!state.fields.empty() && !state.failure) {
    try {
      if (state.header_done)
        state.record();
      else
        state.header();
    } catch (...) {
      state.failure = std::current_exception();
    }
  }
  state.fields.clear();
  if (terminator == '\n' || terminator == -1) {
    ++state.next_line;
    state.line = state.next_line;
  } else if (terminator == '\r') {
    state.line = state.next_line;  // the '\n' of "\r\n" follows and counts the line
  }
}

std::int64_t to_seconds(const date::local_seconds& t) { return t.time_since_epoch().count(); }

/// A UTC offset "±hh:mm" or "±hhmm" (hh ≤ 18, mm ≤ 59), parsed here rather than by date's
/// %z, which has undefined behaviour on malformed offsets such as "-:00".
bool parse_offset(std::string_view text, std::int32_t& minutes) {
  if ((text.size() != 6 && text.size() != 5) || (text[0] != '+' && text[0] != '-')) return false;
  if (text.size() == 6 && text[3] != ':') return false;
  const std::string_view mm = text.substr(text.size() - 2);
  const char digits[4] = {text[1], text[2], mm[0], mm[1]};
  for (char c : digits)
    if (c < '0' || c > '9') return false;
  const int hours = (digits[0] - '0') * 10 + (digits[1] - '0'), mins = (digits[2] - '0') * 10 + (digits[3] - '0');
  if (hours > 18 || mins > 59 || hours * 60 + mins > 18 * 60) return false;
  minutes = (text[0] == '-' ? -1 : 1) * (hours * 60 + mins);
  return true;
}

}  // namespace

bool parse_timestamp(std::string_view text, std::int64_t& local_seconds, std::int32_t& offset_minutes) {
  thread_local std::istringstream in;
  if (text.size() < 16 || (text[10] != ' ' && text[10] != 'T')) return false;
  // Seconds are optional: "HH:MM" is followed by ":SS", then the offset (Z or ±hh:mm).
  const bool seconds = text.size() > 16 && text[16] == ':';
  const std::size_t time_end = seconds ? 19 : 16;
  if (text.size() < time_end) return false;
  // The fixed layout YYYY-MM-DD?HH:MM[:SS], digit by digit, before date's parser sees it: its %S reads a
  // floating-point second and rounds it, undefined behaviour for a field such as ":\xb00" (found by fuzz_time_series).
  for (std::size_t k = 0; k < time_end; ++k) {
    const bool separator = k == 4 || k == 7 || k == 10 || k == 13 || k == 16;
    if (!separator && (text[k] < '0' || text[k] > '9')) return false;
  }
  if (text[4] != '-' || text[7] != '-' || text[13] != ':') return false;
  const std::string_view offset = text.substr(time_end);
  std::int32_t minutes = 0;
  if (offset != "Z" && !parse_offset(offset, minutes)) return false;
  const char* formats[2][2] = {{"%Y-%m-%d %H:%M", "%Y-%m-%dT%H:%M"}, {"%Y-%m-%d %H:%M:%S", "%Y-%m-%dT%H:%M:%S"}};
  in.clear();
  in.str(std::string(text.substr(0, time_end)));
  date::local_seconds t;
  date::from_stream(in, formats[seconds][text[10] == 'T'], t);
  if (in.fail() || in.peek() != std::char_traits<char>::eof()) return false;
  local_seconds = to_seconds(t);
  offset_minutes = minutes;
  return true;
}

std::chrono::local_days TimeSeries::local_day(std::size_t i) const {
  constexpr std::int64_t kDay = 86400;
  const std::int64_t s = local_seconds[i];
  const std::int64_t day = (s >= 0 ? s : s - (kDay - 1)) / kDay;  // floor division
  return std::chrono::local_days(std::chrono::days(day));
}

std::chrono::year_month_day parse_date(std::string_view text, const std::string& key) {
  std::istringstream in{std::string(text)};
  date::year_month_day d{date::year{1970}, date::month{1}, date::day{1}};
  date::from_stream(in, "%Y-%m-%d", d);
  if (in.fail() || in.peek() != std::char_traits<char>::eof() || !d.ok())
    throw Error(key, fmt::format("\"{}\" is not a date; write YYYY-MM-DD, e.g. 2012-01-31", text));
  return std::chrono::year_month_day(std::chrono::year(static_cast<int>(d.year())),
                                     std::chrono::month(static_cast<unsigned>(d.month())),
                                     std::chrono::day(static_cast<unsigned>(d.day())));
}

std::string format_date(std::chrono::year_month_day d) {
  return fmt::format("{:04}-{:02}-{:02}", static_cast<int>(d.year()), static_cast<unsigned>(d.month()),
                     static_cast<unsigned>(d.day()));
}

TimeSeries parse_time_series(std::string_view text, const std::string& source, const TimeSeriesColumns& columns) {
  if (text.size() > kMaxCsvBytes)
    throw Error(fmt::format("{}: is larger than the limit of {} MB for a CSV file", source, kMaxCsvBytes >> 20));
  check_line_lengths(text, source, "CSV file", kMaxCsvLine);
  require_memory_to_parse(source, text.size(), kCsvParseCost);
  // A UTF-8 byte-order mark (Excel's "CSV UTF-8") is not part of the first column's name, as
  // for the TOML and JSON readers.
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  TimeSeries series;
  series.source = source;
  CsvState state;
  state.source = source;
  state.columns = &columns;
  state.series = &series;

  csv_parser parser;
  if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI | CSV_REPALL_NL) != 0)
    throw Error(fmt::format("{}: cannot start the CSV parser (out of memory)", source));
  struct Guard {
    csv_parser* p;
    ~Guard() { csv_free(p); }
  } guard{&parser};
  const bool parsed = csv_parse(&parser, text.data(), text.size(), on_field, on_record, &state) == text.size() &&
                      csv_fini(&parser, on_field, on_record, &state) == 0;
  if (state.failure) std::rethrow_exception(state.failure);
  if (!parsed)
    throw Error(fmt::format("{}:{}: not valid CSV ({})", source, state.next_line, csv_strerror(csv_error(&parser))));
  if (!state.header_done)
    throw Error(fmt::format("{}: is empty; a CSV file needs a header row naming its columns", source));
  if (series.rows() == 0) throw Error(fmt::format("{}: has a header but no data rows", source));
  return series;
}

TimeSeries read_time_series(const std::filesystem::path& file, const TimeSeriesColumns& columns) {
  require_memory_to_parse(file, kCsvParseCost);  // before reading it
  return parse_time_series(read_text_file(file, "CSV file", kMaxCsvBytes), file.string(), columns);
}

}  // namespace smg
