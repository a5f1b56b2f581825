#include "smg/cli/common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "smg/util/edit_distance.hpp"
#include "smg/util/enum_table.hpp"
#include "smg/util/process_group.hpp"
#include "smg/util/error.hpp"

namespace smg::cli {
namespace {

/// A list element or range bound: a finite decimal number (read_decimal).
double parse_number(const std::string& text, const std::string& field) {
  double v = 0;
  if (const std::string why = read_decimal(text, v); !why.empty())
    throw SettingsError(field, why + "; give a list such as 19,20,21 or a range from:to:count");
  if (!std::isfinite(v))
    throw SettingsError(field, fmt::format("\"{}\" is not a finite number; give a list such as 19,20,21 or a range "
                                           "from:to:count",
                                           text));
  return v;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, sep);) parts.push_back(part);
  if (!text.empty() && text.back() == sep) parts.emplace_back();
  return parts;
}

}  // namespace

std::string read_decimal(const std::string& text, double& value) {
  if (text.empty()) return "the value is empty; give one (is a shell variable unset?)";
  double v = 0;
  const char* last = text.data() + text.size();
  const auto [end, error] = std::from_chars(text.data(), last, v, std::chars_format::general);
  if (error == std::errc::result_out_of_range && end == last)
    return fmt::format("\"{}\" is beyond the range of a double (a magnitude from about 4.9e-324 to 1.8e308, or 0)",
                       text);
  if (error != std::errc() || end != last) {
    const bool hex = text.find("0x") != std::string::npos || text.find("0X") != std::string::npos;
    return fmt::format("\"{}\" is not a {}number{}", text, hex ? "decimal " : "",
                       hex ? " (hexadecimal is not read)" : "");
  }
  value = v;
  return {};
}

CLI::Validator setting_checks::decimal_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        return read_decimal(text, v);
      },
      "", "decimal number");
}

std::vector<double> parse_list(const std::string& text, const std::string& field) {
  if (text.find(':') != std::string::npos) {
    const std::vector<std::string> parts = split(text, ':');
    if (parts.size() != 3)
      throw SettingsError(field, fmt::format("\"{}\" is not a range; write from:to:count, e.g. 10:30:21", text));
    const double from = parse_number(parts[0], field), to = parse_number(parts[1], field);
    const double count = parse_number(parts[2], field);
    if (count < 1 || count != std::floor(count) || count > 100000)
      throw SettingsError(field,
                          fmt::format("count {} in \"{}\" must be a whole number from 1 to 100000", parts[2], text));
    if (count == 1 && from != to) throw SettingsError(field, fmt::format("count 1 in \"{}\" needs from = to", text));
    std::vector<double> out;
    const auto k_max = static_cast<int>(count);
    for (int k = 0; k < k_max; ++k) out.push_back(k_max == 1 ? from : from + (to - from) * k / (k_max - 1));
    return out;
  }
  std::vector<double> out;
  for (const std::string& part : split(text, ',')) out.push_back(parse_number(part, field));
  if (out.empty()) throw SettingsError(field, "is empty; give at least one value");
  return out;
}

std::vector<std::size_t> parse_users(const std::string& text, const std::string& field) {
  std::vector<std::size_t> users;
  for (const std::string& part : split(text, ',')) {
    const double v = parse_number(part, field);
    if (v < 1 || v != std::floor(v) || v > 1e15)
      throw SettingsError(field, fmt::format("\"{}\" is not a user; users are numbered 1, 2, …", part));
    users.push_back(static_cast<std::size_t>(v));
  }
  return users;
}

std::array<double, 2> parse_bounds(const std::string& text, const std::string& field) {
  const std::vector<std::string> parts = split(text, ':');
  if (parts.size() != 2)
    throw SettingsError(field, fmt::format("\"{}\" is not a range; write low:high, e.g. 19:21", text));
  return {parse_number(parts[0], field), parse_number(parts[1], field)};
}

CLI::Validator one_of(std::vector<std::string> names) {
  std::string shown = "{";
  for (const std::string& n : names) shown += (shown.size() > 1 ? "," : "") + n;
  CLI::Validator v(
      [names](std::string& text) -> std::string {
        if (std::find(names.begin(), names.end(), text) != names.end()) return {};
        const std::string list = or_list(names);
        std::string lower = text;  // "Sampled" is meant as "sampled"
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
        const std::string guess = nearest_name(lower, names);
        return fmt::format("\"{}\" is not known, must be {}{}", text, list,
                           guess.empty() ? "" : fmt::format(" (did you mean {}?)", guess));
      },
      shown + "}", "one of");
  return v;
}

void add_logging_flags(CLI::App& command, Logging& logging) {
  CLI::Option* quiet = command.add_flag("--quiet", logging.quiet, "Nothing on stderr but errors");
  command.add_flag("--verbose", logging.verbose, "Also notes and details on stderr when it is not a terminal")
      ->excludes(quiet);
}

bool force_progress = false;

namespace {
std::string& last_activity() {
  static std::string what = "before any progress was reported";
  return what;
}
}  // namespace

std::string current_activity() { return last_activity(); }

bool writes_results() { return processes().root(); }

void note(const Logging& logging, const std::string& line) {
  if (!writes_results()) return;
  if (!logging.quiet && (logging.verbose || isatty(fileno(stderr)))) fmt::print(stderr, "{}\n", line);
}

void detail(const Logging& logging, const std::string& line) {
  if (logging.verbose && writes_results()) fmt::print(stderr, "{}\n", line);
}

namespace {

/// Whether a progress line may be printed now: at most one per `interval`, and always
/// when `force` (the first or last update).
std::function<bool(bool)> throttle(std::chrono::milliseconds interval) {
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  return [last, interval](bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - *last < interval) return false;
    *last = now;
    return true;
  };
}

/// A duration as m:ss, or h:mm:ss from an hour on.
std::string clock_text(double seconds) {
  const auto s = static_cast<std::int64_t>(std::llround(std::max(0.0, seconds)));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

/// " (0:12 elapsed, 1.2/s, about 1:51 left)" once the step's rate is known, else "".
std::string timing_text(const app::ProgressEvent& e) {
  if (!e.steps_per_second) return "";
  const double rate = *e.steps_per_second;
  std::string text = fmt::format(" ({} elapsed, ", clock_text(e.elapsed_seconds));
  text += rate >= 100 ? fmt::format("{:.0f}/s", rate)
          : rate >= 1 ? fmt::format("{:.3g}/s", rate)
                      : fmt::format("{:.3g} s each", 1 / rate);
  if (e.remaining_seconds) text += fmt::format(", about {} left", clock_text(*e.remaining_seconds));
  return text + ")";
}

/// One step of a job in words: "pricing grid point 3/9, best U = 9.1 (0:12 elapsed, 4 s each,
/// about 0:24 left)", "FIP iteration 120, max dV = 0.5", "FP+MDP iteration 10/1000".
std::string step_text(const app::ProgressEvent& e) {
  if (e.value && !e.value_name.empty())
    return fmt::format("{} {}/{}, {} = {:.8g}{}", e.task, e.done, e.total, e.value_name, *e.value, timing_text(e));
  if (e.value) return fmt::format("{} {}, max dV = {:.3g}{}", e.task, e.done, *e.value, timing_text(e));
  return fmt::format("{} {}/{}{}", e.task, e.done, e.total, timing_text(e));
}

}  // namespace

app::ProgressCallback progress_printer(const Logging& logging, std::string command) {
  const bool terminal = isatty(fileno(stderr));
  const bool show = !logging.quiet && (force_progress || terminal) && writes_results();
  if (show && !terminal)  // plain lines for a log: the phases, and the steps at most once a second
    return app::with_timing(
        [command = std::move(command), may = throttle(std::chrono::milliseconds(1000))](const app::ProgressEvent& e) {
          last_activity() = e.phase || e.total == 0 ? e.task : fmt::format("{} {}/{}", e.task, e.done, e.total);
          if (e.phase) {
            fmt::print(stderr, "smg {}: {}\n", command, e.task);
          } else if (may(e.done <= 1 || (e.total > 0 && e.done == e.total))) {
            fmt::print(stderr, "smg {}: {}\n", command, step_text(e));
          }
          std::fflush(stderr);
        });
  auto open_line = std::make_shared<bool>(false);  // a \r-line is on the terminal
  // Always a callback: it keeps the last step for the out-of-memory message.
  return app::with_timing([command = std::move(command), open_line, show,
                           may = throttle(std::chrono::milliseconds(100))](const app::ProgressEvent& e) {
    last_activity() = e.phase || e.total == 0 ? e.task : fmt::format("{} {}/{}", e.task, e.done, e.total);
    if (!show) return;
    if (e.phase) {
      fmt::print(stderr, "{}smg {}: {}\n", *open_line ? "\n" : "", command, e.task);
      *open_line = false;
      return;
    }
    const bool last = e.total > 0 && e.done == e.total;
    if (!may(e.done <= 1 || last)) return;
    // Padding covers what a longer line before it left (\x1b[K would too, but not on every terminal).
    fmt::print(stderr, "\r{}    ", step_text(e));
    if (last) fmt::print(stderr, "\n");
    *open_line = !last;
    std::fflush(stderr);
  });
}

}  // namespace smg::cli
