#include "smg/renewables/renewable_chain.hpp"

#include <cmath>
#include <limits>

#include "smg/util/error.hpp"

namespace smg {
namespace {

constexpr double kRowTolerance = 1e-9;

void require_finite(const std::vector<double>& values, const std::string& key) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw Error(fmt::format("{}[{}]", key, i),
                  fmt::format("value {} is not allowed, must be a finite number", values[i]));
}

void require_distribution(const std::vector<double>& row, const std::string& key, std::size_t size) {
  if (row.size() != size)
    throw Error(key, fmt::format("has {} entries, must have {} (one per renewable level)", row.size(), size));
  require_finite(row, key);
  double sum = 0;
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (row[i] < 0)
      throw Error(fmt::format("{}[{}]", key, i), fmt::format("probability {} is negative, must be ≥ 0", row[i]));
    sum += row[i];
  }
  if (std::abs(sum - 1.0) > kRowTolerance) throw Error(key, fmt::format("sums to {:.12g}, must sum to 1 (±1e-9)", sum));
}

}  // namespace

RenewableChain::RenewableChain(std::vector<double> forecast, std::vector<double> levels,
                               std::vector<Matrix> transitions, std::vector<double> initial)
    : forecast_(std::move(forecast)),
      levels_(std::move(levels)),
      transitions_(std::move(transitions)),
      initial_(std::move(initial)) {
  if (forecast_.empty()) throw Error("renewables.forecast", "is empty, must list ê^t for every stage (T ≥ 1)");
  require_finite(forecast_, "renewables.forecast");
  if (levels_.empty()) throw Error("renewables.levels", "is empty, must list at least one forecast-error level");
  require_finite(levels_, "renewables.levels");
  for (std::size_t i = 0; i < levels_.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (levels_[i] == levels_[j])
        throw Error(fmt::format("renewables.levels[{}]", i),
                    fmt::format("level {} is listed twice, levels must be distinct", levels_[i]));

  const std::size_t L = levels_.size();
  const std::size_t T = forecast_.size();
  // Stage games are indexed s = t·L + l in int (both sizes are below 2^31: they are lists).
  if (T * L > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error("renewables.forecast", fmt::format("{} stages × {} levels = {} stage games, more than the limit of {}",
                                                   T, L, T * L, std::numeric_limits<int>::max()));
  if (transitions_.empty()) {
    if (T > 1 && L > 1) throw Error("renewables.transition", "is missing, must give the L×L transition matrix q̂");
    transitions_.assign(1, Matrix(L, std::vector<double>(L, 1.0 / static_cast<double>(L))));
  }
  const bool shared = transitions_.size() == 1;
  if (!shared && transitions_.size() != T - 1)
    throw Error("renewables.transition",
                fmt::format("has {} matrices, must have one shared matrix or T−1 = {} (one per transition)",
                            transitions_.size(), T - 1));
  for (std::size_t m = 0; m < transitions_.size(); ++m) {
    const std::string key = shared ? "renewables.transition" : fmt::format("renewables.transition[{}]", m);
    if (transitions_[m].size() != L)
      throw Error(key, fmt::format("has {} rows, must have {} (one per renewable level)", transitions_[m].size(), L));
    for (std::size_t r = 0; r < L; ++r) require_distribution(transitions_[m][r], fmt::format("{}[{}]", key, r), L);
  }
  if (initial_.empty()) initial_.assign(L, 1.0 / static_cast<double>(L));
  require_distribution(initial_, "renewables.initial", L);

  const std::vector<double> reach = reach_probabilities();
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t l = 0; l < L; ++l)
      if (reach[t * L + l] > 0 && energy(static_cast<int>(t), static_cast<int>(l)) < 0)
        throw Error(fmt::format("renewables.forecast[{}]", t),
                    fmt::format("stage {} with error level {} gives e = {} + ({}) = {} < 0, reachable with probability "
                                "{:.6g}; renewable energy must be ≥ 0 at every reachable state",
                                t + 1, levels_[l], forecast_[t], levels_[l],
                                energy(static_cast<int>(t), static_cast<int>(l)), reach[t * L + l]));
}

std::vector<double> RenewableChain::reach_probabilities() const { return reach_probabilities(initial_); }

std::vector<double> RenewableChain::reach_probabilities_from(int l1) const {
  SMG_CHECK(l1 >= 0 && l1 < levels(), "level {} out of range", l1);
  std::vector<double> first(levels_.size(), 0.0);
  first[l1] = 1.0;
  return reach_probabilities(first);
}

std::vector<double> RenewableChain::reach_probabilities(const std::vector<double>& first) const {
  const int T = stages();
  const int L = levels();
  SMG_CHECK(static_cast<int>(first.size()) == L, "distribution over {} levels, chain has {}", first.size(), L);
  std::vector<double> reach(static_cast<std::size_t>(T) * L, 0.0);
  for (int l = 0; l < L; ++l) reach[l] = first[l];
  // p^{t+1}(ω') = Σ_ω p^t(ω)·q̂^t(ω'|ω)
  for (int t = 0; t + 1 < T; ++t)
    for (int from = 0; from < L; ++from)
      for (int to = 0; to < L; ++to) reach[(t + 1) * L + to] += reach[t * L + from] * transition(t, from, to);
  return reach;
}

}  // namespace smg
