#include "smg/cli/common.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "smg/util/error.hpp"

namespace smg::cli {
namespace {

double parse_number(const std::string& text, const std::string& field) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw SettingsError(
        field, fmt::format("\"{}\" is not a number; give a list such as 19,20,21 or a range from:to:count", text));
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

void add_learn_flags(CLI::App& command, app::LearnSettings& s) {
  // The help says each default as the settings hold it (smg learn and smg price differ).
  add_setting(command, "algorithm", s.algorithm,
              fmt::format("The storage game's learning algorithm: {} (fictitious play with MDP best responses); "
                          "default {}",
                          kStorageAlgorithms.choices(), s.algorithm))
      ->check(CLI::IsMember(kStorageAlgorithms.names()));
  add_setting(command, "iterations", s.iterations, fmt::format("FP iterations K (default {})", s.iterations));
  add_setting(
      command, "variant", s.variant,
      fmt::format("sampled (one sampled episode per iteration) or expected (exact E[D_-i]); default {}", s.variant))
      ->check(CLI::IsMember({"sampled", "expected"}));
  add_setting(
      command, "averaging", s.averaging,
      fmt::format("per-state (docs/model.md 4.6) or reach-weighted (the mixture of whole strategies; with storage only "
                  "this one plays as the beliefs assume); default {}",
                  s.averaging))
      ->check(CLI::IsMember({"per-state", "reach-weighted"}));
  add_setting(command, "checkpoint_every", s.checkpoint_every,
              fmt::format("NashConv every k iterations; 0 log-spaced; -1 every iteration if the path tree has <= 10^4 "
                          "nodes, else log-spaced; default {}",
                          s.checkpoint_every));
  add_setting(command, "nashconv", s.nashconv,
              "Best responses for NashConv: auto (default), tree (exact, history-dependent), markov (MDP), none")
      ->check(CLI::IsMember({"auto", "tree", "markov", "none"}));
  add_setting(command, "node_limit", s.node_limit, "Largest path tree evaluated exactly (default 1000000)");
  add_setting(command, "samples", s.samples,
              "Monte Carlo paths when the tree is too large: 0 (default) as many as --relative-error needs, at most "
              "--max-samples; N >= 2 exactly N");
  add_setting(command, "relative_error", s.relative_error,
              "Target of the chosen path count: standard errors of U and of the users' mean value at most this "
              "fraction of them (default 0.001)");
  add_setting(command, "max_samples", s.max_samples,
              "Cap of the chosen path count: 0 (default) K paths (the learning's cost), at least 128");
  add_setting(command, "policy_step_exponent", s.policy_step_exponent,
              fmt::format("rho in alpha_k = k^-rho, in (0.5, 1] (default {})", s.policy_step_exponent));
  add_setting(command, "belief_step_exponent", s.belief_step_exponent,
              fmt::format("rho in beta_k = k^-rho, in (0.5, 1] (default {})", s.belief_step_exponent));
}

void add_lower_level_flags(CLI::App& command, app::LowerLevelSettings& settings) {
  add_setting(command, "solver", settings.solver,
              "Lower-level solver: potential (exact potential maximiser, default) or fip")
      ->check(CLI::IsMember({"potential", "fip"}));
  add_setting(command, "seed", settings.seed, "Seed of FIP's random initial profile (default: the scenario's, else 1)");
  add_setting(command, "tolerance", settings.tolerance, "FIP stops when max dV <= tolerance (default 1e-9)");
  add_setting(command, "max_iterations", settings.max_iterations, "FIP iteration limit K_max (default 1000000)");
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

void note(const Logging& logging, const std::string& line) {
  if (!logging.quiet && (logging.verbose || isatty(fileno(stderr)))) fmt::print(stderr, "{}\n", line);
}

void detail(const Logging& logging, const std::string& line) {
  if (logging.verbose) fmt::print(stderr, "{}\n", line);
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

/// One step of a job in words: "pricing grid point 3/9, best U = 9.1", "FIP iteration 120,
/// max dV = 0.5", "FP+MDP iteration 10/1000".
std::string step_text(const app::ProgressEvent& e) {
  if (e.value && !e.value_name.empty())
    return fmt::format("{} {}/{}, {} = {:.8g}", e.task, e.done, e.total, e.value_name, *e.value);
  if (e.value) return fmt::format("{} {}, max dV = {:.3g}", e.task, e.done, *e.value);
  return fmt::format("{} {}/{}", e.task, e.done, e.total);
}

}  // namespace

app::ProgressCallback progress_printer(const Logging& logging, std::string command) {
  const bool terminal = isatty(fileno(stderr));
  const bool show = !logging.quiet && (force_progress || terminal);
  if (show && !terminal)  // plain lines for a log: the phases, and the steps at most once a second
    return
        [command = std::move(command), may = throttle(std::chrono::milliseconds(1000))](const app::ProgressEvent& e) {
          last_activity() = e.phase || e.total == 0 ? e.task : fmt::format("{} {}/{}", e.task, e.done, e.total);
          if (e.phase) {
            fmt::print(stderr, "smg {}: {}\n", command, e.task);
          } else if (may(e.done <= 1 || (e.total > 0 && e.done == e.total))) {
            fmt::print(stderr, "smg {}: {}\n", command, step_text(e));
          }
          std::fflush(stderr);
        };
  auto open_line = std::make_shared<bool>(false);  // a \r-line is on the terminal
  // Always a callback: it keeps the last step for the out-of-memory message.
  return [command = std::move(command), open_line, show,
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
    fmt::print(stderr, "\r{}{}", step_text(e), e.value ? "    " : "");
    if (last) fmt::print(stderr, "\n");
    *open_line = !last;
    std::fflush(stderr);
  };
}

}  // namespace smg::cli
