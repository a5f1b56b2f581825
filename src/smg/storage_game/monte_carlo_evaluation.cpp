#include "smg/storage_game/monte_carlo_evaluation.hpp"

#include <chrono>
#include <cmath>

#include "smg/model/error.hpp"
#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/random.hpp"

namespace smg {

int sample_level(const std::vector<double>& distribution, double u) {
  double cumulative = 0;
  int last = 0;
  for (std::size_t l = 0; l < distribution.size(); ++l) {
    if (distribution[l] <= 0) continue;
    last = static_cast<int>(l);
    cumulative += distribution[l];
    if (u < cumulative) return last;
  }
  return last;  // u within rounding of 1
}

ProfileEvaluation evaluate_monte_carlo(const StorageGame& game, const Policy& policy, std::int64_t samples,
                                       std::uint64_t seed) {
  if (samples < 2)
    throw SettingsError("samples",
                        fmt::format("value {} is not allowed, Monte Carlo needs at least 2 samples", samples));
  SMG_CHECK(policy.probability.size() == game.probabilities(), "policy size {} vs {}", policy.probability.size(),
            game.probabilities());
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = game.classes();
  const int T = game.stages(), L = game.levels();
  Rng rng(seed);
  std::vector<double> mu(game.level_entries()), next(game.level_entries());
  std::vector<detail::UserMoments> moments(n);
  std::vector<double> path_value(n), sum(n, 0.0), sum2(n, 0.0);
  std::vector<double> stage_count(static_cast<std::size_t>(T * L), 0.0), stage_demand(stage_count.size(), 0.0),
      stage_price(stage_count.size(), 0.0);
  double leader_sum = 0, leader_sum2 = 0;
  std::vector<double> row(static_cast<std::size_t>(L));
  for (std::int64_t k = 0; k < samples; ++k) {
    std::fill(mu.begin(), mu.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) mu[game.level_index(i, game.initial_storage(i))] = 1;
    std::fill(path_value.begin(), path_value.end(), 0.0);
    double leader = 0;
    int l = sample_level(game.chain().initial(), rng.uniform01());
    for (int t = 0; t < T; ++t) {
      if (t > 0) {
        for (int to = 0; to < L; ++to) row[to] = game.chain().transition(t - 1, l, to);
        l = sample_level(row, rng.uniform01());
      }
      const double a = game.slope(t, l), b = game.intercept(t, l);
      std::fill(next.begin(), next.end(), 0.0);
      double total = 0, variance = 0;
      for (std::size_t i = 0; i < n; ++i) {
        moments[i] = {};
        const std::size_t base = game.level_index(i, 0);
        detail::user_stage(game, policy, i, t, l, mu.data() + base, next.data() + base, moments[i]);
        const double w = game.weight(i);
        total += w * moments[i].demand;
        variance += w * (moments[i].demand2 - moments[i].demand * moments[i].demand);
      }
      for (std::size_t i = 0; i < n; ++i)
        path_value[i] += detail::expected_reward(moments[i], total - moments[i].demand, a, b);
      if (game.leader())
        leader += expected_stage_leader_payoff(*game.leader(), total, variance, a, b, game.energy(t, l));
      const std::size_t s = static_cast<std::size_t>(t * L + l);
      stage_count[s] += 1;
      stage_demand[s] += total;
      stage_price[s] += a * total + b;
      mu.swap(next);
    }
    for (std::size_t i = 0; i < n; ++i) sum[i] += path_value[i], sum2[i] += path_value[i] * path_value[i];
    leader_sum += leader;
    leader_sum2 += leader * leader;
  }
  const double N = static_cast<double>(samples);
  auto standard_error = [N](double s, double s2) {
    const double mean = s / N;
    return std::sqrt(std::max(0.0, (s2 / N - mean * mean)) * N / (N - 1) / N);
  };
  ProfileEvaluation e;
  e.method = EvaluationMethod::MonteCarlo;
  e.exact = false;
  e.nodes = static_cast<std::uint64_t>(samples);
  for (std::size_t i = 0; i < n; ++i) {
    e.values.push_back(sum[i] / N);
    e.value_standard_errors.push_back(standard_error(sum[i], sum2[i]));
  }
  if (game.leader()) {
    e.leader_payoff = leader_sum / N;
    e.leader_standard_error = standard_error(leader_sum, leader_sum2);
  }
  const std::vector<double> reach = game.chain().reach_probabilities();
  for (int t = 0; t < T; ++t)
    for (int l2 = 0; l2 < L; ++l2) {
      const std::size_t s = static_cast<std::size_t>(t * L + l2);
      const double c = stage_count[s];
      e.stages.push_back({t, l2, game.energy(t, l2), reach[s], c > 0 ? stage_demand[s] / c : 0.0,
                          c > 0 ? stage_price[s] / c : game.intercept(t, l2)});
    }
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

}  // namespace smg
