#include "smg/demand_game/fip.hpp"

#include <gtest/gtest.h>

#include "random_games.hpp"
#include "smg/demand_game/stage_game.hpp"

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

}  // namespace
}  // namespace smg
