#include "smg/demand_game/best_response_dynamics.hpp"

#include <algorithm>
#include <limits>
#include <span>
#include <unordered_map>

#include "smg/demand_game/general_stage_game.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

// Each user scans its range in every stage game: parallel from a millisecond of work on (fip.cpp).
constexpr std::size_t kParallelScans = kParallelThreshold * 32;

std::uint64_t profile_hash(const std::vector<std::int32_t>& d) {
  std::uint64_t h = 0x84222325CBF29CE4ull;
  for (std::size_t k = 0; k < d.size(); ++k)
    h = stream_seed(h, static_cast<std::uint64_t>(static_cast<std::uint32_t>(d[k])) ^ (std::uint64_t{k} << 32));
  return h;
}

}  // namespace

BestResponseDynamicsResult run_best_response_dynamics(const Population& users, const std::vector<TwoTierPrice>& prices,
                                                      const std::vector<double>& weights, const FipOptions& options) {
  const std::size_t n = users.size();
  const std::size_t S = prices.size();
  SMG_CHECK(weights.size() == S, "{} weights for {} stage games", weights.size(), S);
  std::vector<GeneralStageGame> games;
  games.reserve(S);
  for (const TwoTierPrice& p : prices) games.emplace_back(users, p);
  std::int64_t range = 0;
  for (std::size_t i = 0; i < n; ++i) range += users.dmax[i] - users.dmin[i] + 1;

  // The same seeded initial profile as FIP.
  std::vector<std::int32_t> d(S * n);
  Rng rng(options.seed);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t s = 0; s < S; ++s)
      d[s * n + i] = static_cast<std::int32_t>(rng.uniform_int(users.dmin[i], users.dmax[i]));
  std::vector<double> totals(S);
  auto retotal = [&] {
    for (std::size_t s = 0; s < S; ++s) {
      std::int64_t t = 0;
      for (std::size_t i = 0; i < n; ++i) t += d[s * n + i];
      totals[s] = static_cast<double>(t);
    }
  };
  retotal();

  BestResponseDynamicsResult result;
  FipTrace& trace = result.trace;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> delta_v(n), zero_weight_gain(n), user_gap(n);
  // The NE gap of the current profile and each user's ΔV: one exact scan per user and stage game.
  auto evaluate = [&] {
    parallel_for(0, static_cast<std::int64_t>(n), static_cast<std::size_t>(range) * S >= kParallelScans,
                 [&](std::int64_t ii) {
                   const auto i = static_cast<std::size_t>(ii);
                   double dv = 0, z = 0, g = 0;
                   for (std::size_t s = 0; s < S; ++s) {
                     const double gain = games[s].best_response_gain(i, d[s * n + i], totals[s]);
                     g = std::max(g, gain);
                     if (weights[s] > 0)
                       dv += weights[s] * gain;
                     else
                       z += gain;
                   }
                   delta_v[i] = dv;
                   zero_weight_gain[i] = z;
                   user_gap[i] = g;
                 });
    return n == 0 ? 0.0 : *std::max_element(user_gap.begin(), user_gap.end());
  };

  std::vector<std::int32_t> best_profile;
  double best_gap = std::numeric_limits<double>::infinity();
  std::int64_t best_iteration = 0;
  std::unordered_map<std::uint64_t, std::int64_t> seen;  // profile hash → iteration (0-based) it started
  double gap = evaluate();
  // The trace and `seen` grow by one entry per iteration: both in the budget, chunk by chunk.
  FipTraceBudget budget(n, options, /*seen_profiles=*/true);
  for (std::int64_t k = 0; k < options.max_iterations; ++k) {
    budget.before_iteration(k);  // the trace's and the record's next chunk, before they are used
    if (gap < best_gap) best_gap = gap, best_profile = d, best_iteration = k + 1;
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (delta_v[i] > delta_v[best]) best = i;
    trace.max_delta_v.push_back(delta_v[best]);
    trace.expected_potential.push_back(nan);
    trace.potential_sum.push_back(nan);
    trace.ne_gap.push_back(gap);
    if (options.record_delta_v) trace.delta_v.insert(trace.delta_v.end(), delta_v.begin(), delta_v.end());
    trace.iterations = k + 1;
    if (options.progress) options.progress(trace.iterations, delta_v[best]);
    if (!(delta_v[best] > options.tolerance)) {
      best = 0;
      for (std::size_t i = 1; i < n; ++i)
        if (zero_weight_gain[i] > zero_weight_gain[best]) best = i;
      if (!(zero_weight_gain[best] > options.tolerance)) {
        trace.updated_user.push_back(-1);
        trace.converged = true;
        break;
      }
    }
    if (const auto [it, fresh] = seen.emplace(profile_hash(d), k); !fresh) {
      // This profile started iteration it->second too: the moves since then repeat forever.
      result.cycle_length = k - it->second;
      trace.iterations = k;  // the repeated profile's evaluation is not a move
      trace.max_delta_v.pop_back();
      trace.expected_potential.pop_back();
      trace.potential_sum.pop_back();
      trace.ne_gap.pop_back();
      if (options.record_delta_v) trace.delta_v.resize(trace.delta_v.size() - n);
      break;
    }
    trace.updated_user.push_back(static_cast<std::int64_t>(best));
    for (std::size_t s = 0; s < S; ++s) {
      std::int32_t& current = d[s * n + best];
      if (games[s].best_response_gain(best, current, totals[s]) > options.tolerance) {
        const std::int32_t next = games[s].best_response(best, totals[s] - current);
        totals[s] += next - current;
        current = next;
      }
    }
    gap = evaluate();
  }
  if (trace.converged) {
    result.kept_iteration = trace.iterations;
    result.kept_last = true;
    result.ne_gap = gap;
  } else if (gap <= best_gap) {  // the last profile (also when the cap is reached before any kept one)
    result.kept_iteration = trace.iterations + 1;
    result.kept_last = true;
    result.ne_gap = gap;
  } else {
    d = std::move(best_profile);
    retotal();
    result.kept_iteration = best_iteration;
    result.kept_last = false;
    result.ne_gap = best_gap;
  }
  result.demands = std::move(d);
  result.totals = std::move(totals);
  return result;
}

}  // namespace smg
