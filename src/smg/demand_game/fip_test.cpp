#include "smg/demand_game/fip.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "random_games.hpp"
#include "smg/demand_game/stage_game.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

struct Instance {
  Population users;
  std::vector<StageCoefficients> stages;
  std::vector<double> weights;
};

// Random stage games; a few of them get weight 0 (unreachable stage games).
Instance random_instance(Rng& rng) {
  Instance x;
  x.users = testing::random_population(rng, static_cast<std::size_t>(rng.uniform_int(1, 30)), 6);
  const auto S = static_cast<std::size_t>(rng.uniform_int(1, 8));
  double sum = 0;
  for (std::size_t s = 0; s < S; ++s) {
    x.stages.push_back(testing::random_coefficients(rng));
    x.stages.back().a = 0.005 + 0.2 * rng.uniform01();
    x.weights.push_back(s > 0 && rng.uniform01() < 0.3 ? 0.0 : rng.uniform01());
    sum += x.weights.back();
  }
  for (double& w : x.weights) w /= sum > 0 ? sum : 1;
  return x;
}

TEST(Fip, EndsAtANashEquilibriumOfEveryStageGameForEverySeed) {
  Rng rng(4242);
  for (int trial = 0; trial < 120; ++trial) {
    const Instance x = random_instance(rng);
    FipOptions options;
    options.seed = static_cast<std::uint64_t>(trial);
    const FipResult r = run_fip(x.users, x.stages, x.weights, options);
    ASSERT_TRUE(r.trace.converged) << "trial " << trial;
    const std::size_t n = x.users.size();
    for (std::size_t s = 0; s < x.stages.size(); ++s) {
      const StageGame g(x.users, x.stages[s]);
      EXPECT_LE(g.ne_gap(std::span<const std::int32_t>(r.demands).subspan(s * n, n)), options.tolerance)
          << "trial " << trial << " stage " << s << " weight " << x.weights[s];
    }
  }
}

TEST(Fip, PotentialNeverDecreasesAlongTheTrace) {
  Rng rng(77);
  for (int trial = 0; trial < 60; ++trial) {
    const Instance x = random_instance(rng);
    FipOptions options;
    options.seed = 1000 + static_cast<std::uint64_t>(trial);
    const FipTrace t = run_fip(x.users, x.stages, x.weights, options).trace;
    ASSERT_EQ(t.expected_potential.size(), static_cast<std::size_t>(t.iterations));
    for (std::size_t k = 1; k < t.expected_potential.size(); ++k) {
      EXPECT_GE(t.expected_potential[k], t.expected_potential[k - 1] - 1e-9) << "trial " << trial << " k " << k;
      EXPECT_GE(t.potential_sum[k], t.potential_sum[k - 1] - 1e-9) << "trial " << trial << " k " << k;
    }
  }
}

TEST(Fip, RecordsDeltaVOfEveryUserAtEveryIterationOnlyWhenAsked) {
  Rng rng(3);
  const Instance x = random_instance(rng);
  FipOptions options;
  EXPECT_TRUE(run_fip(x.users, x.stages, x.weights, options).trace.delta_v.empty());
  options.record_delta_v = true;
  const FipTrace t = run_fip(x.users, x.stages, x.weights, options).trace;
  ASSERT_EQ(t.delta_v.size(), static_cast<std::size_t>(t.iterations) * x.users.size());
  for (std::int64_t k = 0; k < t.iterations; ++k) {
    double max_dv = 0;
    for (std::size_t i = 0; i < x.users.size(); ++i) {
      EXPECT_GE(t.delta_v[k * x.users.size() + i], -1e-12);
      max_dv = std::max(max_dv, t.delta_v[k * x.users.size() + i]);
    }
    EXPECT_DOUBLE_EQ(t.max_delta_v[k], max_dv);
  }
  EXPECT_EQ(t.updated_user.back(), -1);
  EXPECT_LE(t.max_delta_v.back(), FipOptions{}.tolerance);
}

TEST(Fip, SameSeedSameResultAndKMaxStops) {
  Rng rng(8);
  const Instance x = random_instance(rng);
  FipOptions options;
  options.seed = 17;
  const FipResult a = run_fip(x.users, x.stages, x.weights, options);
  const FipResult b = run_fip(x.users, x.stages, x.weights, options);
  EXPECT_EQ(a.demands, b.demands);
  EXPECT_EQ(a.trace.updated_user, b.trace.updated_user);
  options.max_iterations = 1;
  const FipResult one = run_fip(x.users, x.stages, x.weights, options);
  EXPECT_EQ(one.trace.iterations, 1);
}

// The trace's budget is asked for a first chunk, then for doubling chunks up to K_max, each
// before the trace grows past what was allowed; a refusal stops the run there (mid-run).
TEST(Fip, TheTraceIsBudgetedChunkByChunkAsItGrows) {
  Rng rng(99);
  const Instance x = random_instance(rng);
  const std::size_t n = x.users.size();
  FipOptions options;
  options.record_delta_v = true;
  options.tolerance = -1;  // never converges: runs K_max iterations
  options.max_iterations = 40;
  // With chunk bytes of 16 MiB one iteration is far less: the first chunk is all of K_max.
  EXPECT_EQ(fip_trace_first_chunk(n, options), 40);
  options.max_iterations = std::int64_t{1} << 40;
  const long double one = fip_trace_bytes(n, true, 1);
  EXPECT_EQ(one, 2.0L * (5 + static_cast<long double>(n)) * sizeof(double));
  const auto first = static_cast<std::int64_t>(std::floor(kFipTraceFirstChunkBytes / one));
  EXPECT_EQ(fip_trace_first_chunk(n, options), first);

  // K_max = 5·first + 3: asked for first, 2·first, 4·first, then K_max; refused at 4·first.
  options.max_iterations = 5 * first + 3;
  std::vector<std::pair<std::int64_t, long double>> asked;
  options.trace_budget = [&](std::int64_t iterations, long double bytes) {
    asked.emplace_back(iterations, bytes);
    if (iterations > 3 * first) throw Error("max_iterations", "refused");
  };
  std::int64_t last_progress = 0;
  options.progress = [&](std::int64_t k, double) { last_progress = k; };
  EXPECT_THROW(run_fip(x.users, x.stages, x.weights, options), Error);
  ASSERT_EQ(asked.size(), 3u);
  for (std::size_t j = 0; j < asked.size(); ++j) {
    EXPECT_EQ(asked[j].first, first << j);
    EXPECT_EQ(asked[j].second, fip_trace_bytes(n, true, first << j));
  }
  EXPECT_EQ(last_progress, 2 * first);  // the iterations allowed were run, not one more

  // Allowed: every chunk up to K_max is asked for once, and the run ends at K_max.
  asked.clear();
  options.trace_budget = [&](std::int64_t iterations, long double bytes) { asked.emplace_back(iterations, bytes); };
  const FipResult r = run_fip(x.users, x.stages, x.weights, options);
  EXPECT_EQ(r.trace.iterations, 5 * first + 3);
  ASSERT_EQ(asked.size(), 4u);
  EXPECT_EQ(asked.back().first, 5 * first + 3);
  EXPECT_EQ(r.trace.delta_v.size(), static_cast<std::size_t>(5 * first + 3) * n);
}

}  // namespace
}  // namespace smg
