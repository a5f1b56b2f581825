#include "smg/demand_game/fip.hpp"

#include "smg/demand_game/stage_game.hpp"
#include <algorithm>
#include <cmath>

#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

// One parallel region per FIP iteration must amortise its barrier: only from about a
// millisecond of work (10^6 best responses) on. Below it, waiting on a descheduled thread
// of a shared machine costs far more than the loop.
constexpr std::size_t kFipParallelThreshold = kParallelThreshold * 32;

}  // namespace

long double fip_trace_bytes(std::size_t users, bool record_delta_v, std::int64_t iterations, bool seen_profiles) {
  const long double per_iteration =
      5 * sizeof(double) + (record_delta_v ? static_cast<long double>(users) * sizeof(double) : 0);
  return static_cast<long double>(iterations) * (2 * per_iteration + (seen_profiles ? kSeenProfileBytes : 0));
}

std::int64_t fip_trace_first_chunk(std::size_t users, const FipOptions& options, bool seen_profiles) {
  const long double one = fip_trace_bytes(users, options.record_delta_v, 1, seen_profiles);
  const long double fit = std::floor(kFipTraceFirstChunkBytes / one);
  if (fit >= static_cast<long double>(options.max_iterations)) return std::max<std::int64_t>(options.max_iterations, 1);
  return std::max<std::int64_t>(static_cast<std::int64_t>(fit), 1);
}

void FipTraceBudget::grow() {
  const std::int64_t k_max = std::max<std::int64_t>(options_.max_iterations, 1);
  const std::int64_t next = checked_ == 0 ? fip_trace_first_chunk(users_, options_, seen_profiles_)
                                          : (checked_ >= k_max - checked_ ? k_max : 2 * checked_);
  const long double bytes = fip_trace_bytes(users_, options_.record_delta_v, next, seen_profiles_);
  if (options_.trace_budget)
    options_.trace_budget(next, bytes);
  else
    require_memory(
        bytes,
        fmt::format("{} of {} of up to {} iterations on {} users",
                    seen_profiles_ ? "best-response dynamics' trace and record of the profiles seen" : "FIP's trace",
                    next, k_max, users_),
        "max_iterations", "lower `max_iterations`");
  checked_ = next;
}

FipResult run_fip(const Population& users, const std::vector<StageCoefficients>& stages,
                  const std::vector<double>& weights, const FipOptions& options) {
  const std::size_t n = users.size();
  const std::size_t S = stages.size();
  SMG_CHECK(weights.size() == S, "{} weights for {} stage games", weights.size(), S);
  std::vector<StageGame> games;
  games.reserve(S);
  for (const StageCoefficients& c : stages) games.emplace_back(users, c);

  FipResult result;
  std::vector<std::int32_t>& d = result.demands;
  d.resize(S * n);
  Rng rng(options.seed);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t s = 0; s < S; ++s)
      d[s * n + i] = static_cast<std::int32_t>(rng.uniform_int(users.dmin[i], users.dmax[i]));
  std::vector<double>& totals = result.totals;
  totals.resize(S);
  for (std::size_t s = 0; s < S; ++s) totals[s] = static_cast<double>(StageGame::total(std::span(d).subspan(s * n, n)));

  FipTrace& trace = result.trace;
  std::vector<double> delta_v(n), zero_weight_gain(n);
  FipTraceBudget budget(n, options);
  for (std::int64_t k = 0; k < options.max_iterations; ++k) {
    budget.before_iteration(k);  // the trace's next chunk, before it is used
    parallel_for(0, static_cast<std::int64_t>(n), n * S >= kFipParallelThreshold, [&](std::int64_t ii) {
      const auto i = static_cast<std::size_t>(ii);
      double dv = 0, z = 0;
      for (std::size_t s = 0; s < S; ++s) {
        const double gain = games[s].best_response_gain(i, d[s * n + i], totals[s]);
        if (weights[s] > 0)
          dv += weights[s] * gain;
        else
          z += gain;
      }
      delta_v[i] = dv;
      zero_weight_gain[i] = z;
    });
    double expected = 0, sum = 0;
    for (std::size_t s = 0; s < S; ++s) {
      const double phi = games[s].potential(std::span<const std::int32_t>(d).subspan(s * n, n));
      expected += weights[s] * phi;
      sum += phi;
    }
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (delta_v[i] > delta_v[best]) best = i;
    trace.max_delta_v.push_back(delta_v[best]);
    trace.expected_potential.push_back(expected);
    trace.potential_sum.push_back(sum);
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
    trace.updated_user.push_back(static_cast<std::int64_t>(best));
    for (std::size_t s = 0; s < S; ++s) {
      std::int32_t& current = d[s * n + best];
      if (games[s].best_response_gain(best, current, totals[s]) > options.tolerance) {
        const std::int32_t next = games[s].best_response(best, totals[s] - current);
        totals[s] += next - current;
        current = next;
      }
    }
  }
  return result;
}

}  // namespace smg
