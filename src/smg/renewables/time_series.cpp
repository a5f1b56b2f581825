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

#include "smg/model/error.hpp"

namespace smg {
namespace {

/// Reads a whole file into memory (the shipped series is 2 MB).
std::string read_all(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the CSV file ({})", file.string(), std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(fmt::format("{}: cannot read the CSV file", file.string()));
  return text.str();
}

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
        if (fields[i] == name) return i;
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

}  // namespace

bool parse_timestamp(std::string_view text, std::int64_t& local_seconds, std::int32_t& offset_minutes) {
  thread_local std::istringstream in;
  if (text.size() < 16 || (text[10] != ' ' && text[10] != 'T')) return false;
  const bool zulu = text.back() == 'Z';
  if (zulu) text.remove_suffix(1);
  // Seconds are optional: "HH:MM" is followed by the offset sign (or nothing, for Z) at 16.
  const bool seconds = text.size() > 16 && text[16] == ':';
  const char* formats_space[2][2] = {{"%Y-%m-%d %H:%M%Ez", "%Y-%m-%d %H:%M%z"},
                                     {"%Y-%m-%d %H:%M:%S%Ez", "%Y-%m-%d %H:%M:%S%z"}};
  const char* formats_t[2][2] = {{"%Y-%m-%dT%H:%M%Ez", "%Y-%m-%dT%H:%M%z"},
                                 {"%Y-%m-%dT%H:%M:%S%Ez", "%Y-%m-%dT%H:%M:%S%z"}};
  const char* zulu_formats[2][2] = {{"%Y-%m-%d %H:%M", "%Y-%m-%dT%H:%M"}, {"%Y-%m-%d %H:%M:%S", "%Y-%m-%dT%H:%M:%S"}};
  const int n_formats = zulu ? 1 : 2;
  for (int k = 0; k < n_formats; ++k) {
    const char* format =
        zulu ? zulu_formats[seconds][text[10] == 'T'] : (text[10] == 'T' ? formats_t : formats_space)[seconds][k];
    in.clear();
    in.str(std::string(text));
    date::local_seconds t;
    std::chrono::minutes offset{0};
    date::from_stream(in, format, t, static_cast<std::string*>(nullptr), zulu ? nullptr : &offset);
    if (in.fail() || in.peek() != std::char_traits<char>::eof()) continue;
    if (std::chrono::abs(offset) > std::chrono::hours(18)) return false;
    local_seconds = to_seconds(t);
    offset_minutes = static_cast<std::int32_t>(offset.count());
    return true;
  }
  return false;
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
  return parse_time_series(read_all(file), file.string(), columns);
}

}  // namespace smg
