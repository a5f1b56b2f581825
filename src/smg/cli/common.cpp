#include "smg/cli/common.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "smg/demand_game/lifting.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/model/error.hpp"

namespace smg::cli {
namespace {

double parse_number(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw Error(option,
                fmt::format("\"{}\" is not a number; give a list such as 19,20,21 or a range from:to:count", text));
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

Scenario load_demand_game_scenario(const std::string& file) {
  Scenario scenario = load_scenario(file);
  try {
    require_demand_game(scenario.users, scenario.chain);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", file, e.what()));
  }
  return scenario;
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  if (text.find(':') != std::string::npos) {
    const std::vector<std::string> parts = split(text, ':');
    if (parts.size() != 3)
      throw Error(option, fmt::format("\"{}\" is not a range; write from:to:count, e.g. 10:30:21", text));
    const double from = parse_number(parts[0], option), to = parse_number(parts[1], option);
    const double count = parse_number(parts[2], option);
    if (count < 1 || count != std::floor(count) || count > 100000)
      throw Error(option, fmt::format("count {} in \"{}\" must be a whole number from 1 to 100000", parts[2], text));
    if (count == 1 && from != to) throw Error(option, fmt::format("count 1 in \"{}\" needs from = to", text));
    std::vector<double> out;
    const auto k_max = static_cast<int>(count);
    for (int k = 0; k < k_max; ++k) out.push_back(k_max == 1 ? from : from + (to - from) * k / (k_max - 1));
    return out;
  }
  std::vector<double> out;
  for (const std::string& part : split(text, ',')) out.push_back(parse_number(part, option));
  if (out.empty()) throw Error(option, "is empty; give at least one value");
  return out;
}

void SolverFlags::add_to(CLI::App& command) {
  command.add_option("--solver", solver, "Lower-level solver: potential (exact potential maximiser, default) or fip")
      ->check(CLI::IsMember({"potential", "fip"}));
  command.add_option("--seed", seed, "Seed of FIP's random initial profile (default: the scenario's, else 1)");
  command.add_option("--tolerance", tolerance, "FIP stops when max dV <= tolerance (default 1e-9)")
      ->check(CLI::NonNegativeNumber);
  command.add_option("--max-iterations", max_iterations, "FIP iteration limit K_max (default 1000000)")
      ->check(CLI::PositiveNumber);
}

DemandGameOptions SolverFlags::options(const Scenario& scenario) const {
  DemandGameOptions o;
  o.solver = parse_solver_kind(solver.value_or(scenario.solver.method));
  o.fip.seed = seed.value_or(scenario.solver.seed);
  o.fip.tolerance = tolerance.value_or(scenario.solver.tolerance);
  o.fip.max_iterations = max_iterations.value_or(scenario.solver.max_iterations);
  return o;
}

void note(bool quiet, const std::string& line) {
  if (!quiet && isatty(fileno(stderr))) fmt::print(stderr, "{}\n", line);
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

}  // namespace

std::function<void(std::size_t, std::size_t)> progress_reporter(bool quiet, std::string what) {
  if (quiet || !isatty(fileno(stderr))) return {};
  return [what = std::move(what), may = throttle(std::chrono::milliseconds(100))](std::size_t done, std::size_t total) {
    if (!may(done == total)) return;
    fmt::print(stderr, "\r{} {}/{}{}", what, done, total, done == total ? "\n" : "");
    std::fflush(stderr);
  };
}

std::function<void(std::int64_t, double)> fip_progress_reporter(bool quiet) {
  if (quiet || !isatty(fileno(stderr))) return {};
  return [may = throttle(std::chrono::milliseconds(200))](std::int64_t k, double max_delta_v) {
    if (!may(k <= 1)) return;
    fmt::print(stderr, "\rFIP iteration {}, max dV = {:.3g}    ", k, max_delta_v);
    std::fflush(stderr);
  };
}

}  // namespace smg::cli
