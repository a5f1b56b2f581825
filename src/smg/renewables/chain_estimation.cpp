#include "smg/renewables/chain_estimation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"

namespace smg {
namespace {

std::vector<double> automatic_levels(int k, double mad, double round) {
  if (k < 1 || k > 99) throw SettingsError("auto_levels", fmt::format("value {} is out of range, must be in 1..99", k));
  if (!std::isfinite(round) || round < 0)
    throw SettingsError("round_levels", fmt::format("value {} is not allowed, must be a finite number ≥ 0", round));
  double m = mad;
  if (round > 0) m = std::round(m / round) * round;
  if (k > 1 && !(m > 0))
    throw SettingsError("auto_levels",
                        fmt::format("the mean absolute deviation {:.6g}{} leaves no spread for {} levels; give "
                                    "`levels`, or a smaller rounding step",
                                    mad, round > 0 ? fmt::format(" rounds to {:.6g}", m) : "", k));
  std::vector<double> levels;
  for (int j = 0; j < k; ++j) {
    // Highest first; centred on 0 with spacing m.
    const double position = (k - 1) / 2.0 - j;
    levels.push_back(position == 0 ? 0.0 : position * m);
  }
  return levels;
}

std::string level_name(double level) { return fmt::format("{:+.6g}", level); }

/// ê^t = (1/R) Σ_r ζ[r][t], the deviations ζ − ê and their mean absolute size.
void forecast_and_deviations(const ReplicateMatrix& zeta, ChainEstimate& e) {
  const int R = zeta.replicates(), T = zeta.stages();
  e.forecast.assign(T, 0.0);
  for (int t = 0; t < T; ++t) {
    double sum = 0;
    for (int r = 0; r < R; ++r) sum += zeta.values[r][t];
    e.forecast[t] = sum / R;
  }
  e.deviations.assign(R, std::vector<double>(T));
  double absolute = 0;
  for (int r = 0; r < R; ++r)
    for (int t = 0; t < T; ++t) absolute += std::abs(e.deviations[r][t] = zeta.values[r][t] - e.forecast[t]);
  e.mean_absolute_deviation = absolute / (static_cast<double>(R) * T);
  // Identical replicates give deviations of rounding noise only (ê = Σ ζ / R is not always ζ
  // exactly, e.g. ±3.5e-18): that is no spread, not levels of that size.
  double largest = 0;
  for (const auto& row : zeta.values)
    for (const double v : row) largest = std::max(largest, std::abs(v));
  if (e.mean_absolute_deviation <= 4 * std::numeric_limits<double>::epsilon() * largest) e.mean_absolute_deviation = 0;
}

/// The levels ω: chosen from the spread, or as given (finite, distinct, not too many).
void choose_levels(const ChainEstimationOptions& options, ChainEstimate& e) {
  if (options.levels.empty()) {
    e.levels = automatic_levels(options.auto_levels, e.mean_absolute_deviation, options.round_levels);
    e.auto_levels = true;
  } else {
    // The L×L matrices (and the distinctness check) grow as L²: far more levels than any
    // chain uses are refused before that work. The levels are a setting (--levels, levels=):
    // what is wrong with them is bad usage naming it, as for auto_levels.
    constexpr std::size_t kMaxLevels = 1000;
    if (options.levels.size() > kMaxLevels)
      throw SettingsError("levels",
                          fmt::format("has {} levels, more than the limit of {}", options.levels.size(), kMaxLevels));
    e.levels = options.levels;
    for (std::size_t i = 0; i < e.levels.size(); ++i) {
      if (!std::isfinite(e.levels[i]))
        throw SettingsError(fmt::format("levels[{}]", i),
                            fmt::format("value {} is not allowed, must be a finite number", e.levels[i]));
      for (std::size_t j = 0; j < i; ++j)
        if (e.levels[i] == e.levels[j])
          throw SettingsError(fmt::format("levels[{}]", i),
                              fmt::format("level {} is listed twice (values {} and {}), levels must be distinct",
                                          e.levels[i], j + 1, i + 1));
    }
  }
}

/// Each replicate's level at every stage: the nearest (keeping ê + ω ≥ 0 if asked).
void assign_levels(const ChainEstimationOptions& options, ChainEstimate& e) {
  const int R = static_cast<int>(e.deviations.size()), T = static_cast<int>(e.forecast.size());
  e.level_index.assign(R, std::vector<int>(T));
  for (int r = 0; r < R; ++r)
    for (int t = 0; t < T; ++t) {
      const int l = options.nonnegative_energy ? nearest_nonnegative_level(e.levels, e.deviations[r][t], e.forecast[t])
                                               : nearest_level(e.levels, e.deviations[r][t]);
      if (l < 0)
        throw SettingsError("levels",
                            fmt::format("no level ω keeps ê + ω ≥ 0 at stage {} (ê = {:.6g}); include a level ≥ {:.6g}",
                                        t + 1, e.forecast[t], -e.forecast[t]));
      e.level_index[r][t] = l;
    }
}

/// The counts of consecutive-stage pairs ω^t → ω^{t+1} over every replicate, per stage or pooled.
void count_transitions(const ChainEstimationOptions& options, ChainEstimate& e) {
  const int R = static_cast<int>(e.level_index.size()), T = static_cast<int>(e.forecast.size());
  const int L = static_cast<int>(e.levels.size());
  const int matrices = options.per_stage ? T - 1 : 1;
  require_memory(static_cast<long double>(matrices) * L * L * (sizeof(long) + sizeof(double)),
                 fmt::format("{} transition matrices of {} × {} levels", matrices, L, L), "levels", "use fewer levels");
  e.counts.assign(matrices, std::vector<std::vector<long>>(L, std::vector<long>(L, 0)));
  for (int r = 0; r < R; ++r)
    for (int t = 0; t + 1 < T; ++t) ++e.counts[options.per_stage ? t : 0][e.level_index[r][t]][e.level_index[r][t + 1]];
}

/// A row of counts as probabilities with add-λ smoothing; throws Error("transition", what) for
/// a row without observations and without smoothing.
std::vector<double> normalised(const std::vector<long>& counts, double lambda, const std::string& what) {
  long total = 0;
  for (long c : counts) total += c;
  if (total == 0 && lambda == 0) throw Error("transition", what);
  std::vector<double> p(counts.size());
  const double denominator = static_cast<double>(total) + lambda * static_cast<double>(counts.size());
  for (std::size_t j = 0; j < counts.size(); ++j) p[j] = (static_cast<double>(counts[j]) + lambda) / denominator;
  return p;
}

/// The transition matrices from the counts (add-λ, or an empty row kept as "stay" if asked).
void transition_matrices(const ChainEstimationOptions& options, ChainEstimate& e) {
  const int L = static_cast<int>(e.levels.size()), matrices = static_cast<int>(e.counts.size());
  const double lambda = options.smoothing.value_or(0.0);
  // λ·L in the denominators must stay finite (else every probability is 0 and the chain is
  // refused with another option's advice).
  if (!std::isfinite(lambda * L * 2))
    throw SettingsError("smoothing",
                        fmt::format("value {:g} is too large for {} levels: λ·L overflows; must be at most {:g} (a "
                                    "λ far above the counts makes every row uniform already)",
                                    lambda, L, std::numeric_limits<double>::max() / (2.0 * L)));
  for (int k = 0; k < matrices; ++k) {
    Matrix q;
    for (int a = 0; a < L; ++a) {
      if (lambda == 0 && options.fill_empty_rows &&
          std::all_of(e.counts[k][a].begin(), e.counts[k][a].end(), [](long c) { return c == 0; })) {
        std::vector<double> stay(L, 0.0);
        stay[a] = 1;
        q.push_back(std::move(stay));
        e.filled_rows.emplace_back(k, a);
        continue;
      }
      q.push_back(normalised(
          e.counts[k][a], lambda,
          fmt::format(
              "the row of level {} has no observations{}: no replicate leaves that level; give `smoothing` λ "
              "(add-λ), {}or fewer/other levels",
              level_name(e.levels[a]), options.per_stage ? fmt::format(" at step {} → {}", k + 1, k + 2) : "",
              options.per_stage ? "pooled matrices (no `per_stage`), `empty_rows=stay`, " : "`empty_rows=stay`, ")));
    }
    e.transition.push_back(std::move(q));
  }
}

/// p¹: the replicates' levels at stage 1 (empirical) or uniform.
void initial_distribution(const ChainEstimationOptions& options, ChainEstimate& e) {
  const int R = static_cast<int>(e.level_index.size()), L = static_cast<int>(e.levels.size());
  const double lambda = options.smoothing.value_or(0.0);
  e.initial_counts.assign(L, 0);
  for (int r = 0; r < R; ++r) ++e.initial_counts[e.level_index[r][0]];
  if (options.empirical_initial)
    e.initial = normalised(e.initial_counts, lambda, "stage 1 has no replicates");  // R > 0, so never thrown
  else
    e.initial.assign(L, 1.0 / L);
}

}  // namespace

int nearest_level(const std::vector<double>& levels, double deviation) {
  return nearest_nonnegative_level(levels, deviation, std::numeric_limits<double>::infinity());
}

int nearest_nonnegative_level(const std::vector<double>& levels, double deviation, double forecast) {
  int best = -1;
  for (int l = 0; l < static_cast<int>(levels.size()); ++l) {
    if (forecast + levels[l] < 0) continue;
    if (best < 0) {
      best = l;
      continue;
    }
    const double d = std::abs(deviation - levels[l]), b = std::abs(deviation - levels[best]);
    if (d < b || (d == b && (std::abs(levels[l]) < std::abs(levels[best]) ||
                             (std::abs(levels[l]) == std::abs(levels[best]) && levels[l] > levels[best]))))
      best = l;
  }
  return best;
}

ChainEstimate estimate_chain(const ReplicateMatrix& zeta, const ChainEstimationOptions& options) {
  const int R = zeta.replicates(), T = zeta.stages();
  SMG_CHECK(R > 0, "a replicate matrix has {} replicates", R);
  for (const auto& row : zeta.values)
    SMG_CHECK(static_cast<int>(row.size()) == T, "row of {} values, {} stages", row.size(), T);
  if (T < 2)
    throw SettingsError("days", fmt::format("gives {} stage; a chain needs at least 2 stages to have transitions", T));
  if (options.smoothing && !(std::isfinite(*options.smoothing) && *options.smoothing > 0))
    throw SettingsError(
        "smoothing", fmt::format("value {} is not allowed, must be a finite number > 0 (add-λ)", *options.smoothing));

  ChainEstimate e;
  e.smoothing = options.smoothing;
  e.nonnegative_energy = options.nonnegative_energy;
  e.per_stage = options.per_stage;
  e.empirical_initial = options.empirical_initial;

  forecast_and_deviations(zeta, e);
  choose_levels(options, e);
  assign_levels(options, e);
  count_transitions(options, e);
  transition_matrices(options, e);
  initial_distribution(options, e);
  return e;
}

RenewableChain to_renewable_chain(const ChainEstimate& e) {
  return RenewableChain(e.forecast, e.levels, e.transition, e.initial);
}

}  // namespace smg
