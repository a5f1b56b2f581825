#include "smg/util/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace smg {
namespace {

// A journal keeps an engine's state as text: an engine given it draws what the first draws next,
// and a text that is not a state leaves the engine as it was.
TEST(Rng, AStateGivenToAnotherEngineDrawsTheSameNumbers) {
  Rng first(11);
  for (int j = 0; j < 1000; ++j) first.uniform01();
  Rng second(12);
  ASSERT_TRUE(second.set_state(first.state()));
  for (int j = 0; j < 100; ++j) ASSERT_EQ(first.uniform01(), second.uniform01()) << j;
  Rng third(13), untouched(13);
  EXPECT_FALSE(third.set_state("not a state"));
  for (int j = 0; j < 10; ++j) ASSERT_EQ(third.uniform01(), untouched.uniform01()) << j;
}

// Binomial draws against the exact probabilities: small n (Bernoulli sums) and large n
// (inversion from the mode), chi-square over the outcomes with expected count ≥ 5.
TEST(Rng, BinomialHasTheBinomialDistribution) {
  for (const auto& [n, p] : {std::pair<std::int64_t, double>{7, 0.3}, {200, 0.42}, {5000, 0.03}, {1000000, 0.5}}) {
    Rng rng(17);
    constexpr int kDraws = 40000;
    const double mean = static_cast<double>(n) * p, sd = std::sqrt(mean * (1 - p));
    // Outcomes within ±4 sd, the rest pooled at the ends.
    const std::int64_t lo = std::max<std::int64_t>(0, static_cast<std::int64_t>(mean - 4 * sd));
    const std::int64_t hi = std::min<std::int64_t>(n, static_cast<std::int64_t>(mean + 4 * sd) + 1);
    std::vector<double> observed(static_cast<std::size_t>(hi - lo + 1), 0.0);
    double sum = 0;
    for (int k = 0; k < kDraws; ++k) {
      const std::int64_t x = rng.binomial(n, p);
      ASSERT_GE(x, 0);
      ASSERT_LE(x, n);
      sum += static_cast<double>(x);
      observed[static_cast<std::size_t>(std::clamp(x, lo, hi) - lo)] += 1;
    }
    EXPECT_NEAR(sum / kDraws, mean, 5 * sd / std::sqrt(kDraws));
    double chi2 = 0;
    int cells = 0;
    double pooled_obs = 0, pooled_exp = 0;
    for (std::int64_t x = lo; x <= hi; ++x) {
      const double pmf = std::exp(std::lgamma(n + 1.0) - std::lgamma(x + 1.0) - std::lgamma(n - x + 1.0) +
                                  static_cast<double>(x) * std::log(p) + static_cast<double>(n - x) * std::log(1 - p));
      const double expected = pmf * kDraws, obs = observed[static_cast<std::size_t>(x - lo)];
      if (x == lo || x == hi || expected < 5) {
        pooled_obs += obs, pooled_exp += expected;
        continue;
      }
      chi2 += (obs - expected) * (obs - expected) / expected;
      ++cells;
    }
    // The tails beyond ±4 sd have probability < 1e-4: pooled with the rare cells.
    EXPECT_NEAR(pooled_obs, pooled_exp, 5 * std::sqrt(pooled_exp + 1) + 0.001 * kDraws);
    // χ² with `cells` degrees of freedom: mean cells, sd √(2·cells); 5 sd above is a real defect.
    EXPECT_LT(chi2, cells + 5 * std::sqrt(2.0 * cells)) << "n " << n << " p " << p;
  }
  Rng rng(1);
  EXPECT_EQ(rng.binomial(10, 0), 0);
  EXPECT_EQ(rng.binomial(10, 1), 10);
  EXPECT_EQ(rng.binomial(0, 0.5), 0);
}

}  // namespace
}  // namespace smg
