#include "smg/renewables/renewable_chain.hpp"

#include <gtest/gtest.h>

#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

const Matrix kSourceQ = {{5.0 / 11, 5.0 / 11, 1.0 / 11}, {1.0 / 4, 7.0 / 16, 5.0 / 16}, {2.0 / 9, 4.0 / 9, 1.0 / 3}};

TEST(RenewableChain, ReachProbabilitiesSumToOneAtEveryStage) {
  Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int T = 1 + static_cast<int>(rng.uniform_int(0, 8));
    const int L = 1 + static_cast<int>(rng.uniform_int(0, 4));
    std::vector<double> forecast(T, 100.0), levels(L);
    for (int l = 0; l < L; ++l) levels[l] = 10.0 * l;
    const bool shared = rng.uniform01() < 0.5;
    std::vector<Matrix> q(shared ? 1 : std::max(1, T - 1), Matrix(L, std::vector<double>(L)));
    for (Matrix& m : q)
      for (auto& row : m) {
        double sum = 0;
        for (double& x : row) sum += (x = rng.uniform01() + 1e-3);
        for (double& x : row) x /= sum;
      }
    if (T == 1) q.resize(1);
    const RenewableChain chain(forecast, levels, q);
    for (const auto& reach : {chain.reach_probabilities(), chain.reach_probabilities_from(L - 1)})
      for (int t = 0; t < T; ++t) {
        double sum = 0;
        for (int l = 0; l < L; ++l) sum += reach[t * L + l];
        EXPECT_NEAR(sum, 1.0, 1e-12) << "trial " << trial << " stage " << t;
      }
  }
}

TEST(RenewableChain, ReachFromAKnownFirstLevelIsTheMatrixRow) {
  const RenewableChain chain({50, 110, 90}, {20, 0, -20}, {kSourceQ});
  const std::vector<double> reach = chain.reach_probabilities_from(1);
  EXPECT_EQ(reach[0], 0.0);
  EXPECT_EQ(reach[1], 1.0);
  EXPECT_DOUBLE_EQ(reach[3 + 0], 1.0 / 4);
  EXPECT_DOUBLE_EQ(reach[3 + 1], 7.0 / 16);
  // Stage 3: Σ_ω q(ω|0)·q(ω'=+20|ω) = 1/4·5/11 + 7/16·1/4 + 5/16·2/9.
  EXPECT_NEAR(reach[6 + 0], 0.25 * 5 / 11 + 7.0 / 16 * 0.25 + 5.0 / 16 * 2 / 9, 1e-15);
}

TEST(RenewableChain, RejectsRowsThatAreNotDistributions) {
  Matrix bad = kSourceQ;
  bad[1][2] += 0.02;
  try {
    RenewableChain({50, 110}, {20, 0, -20}, {bad});
    FAIL() << "accepted a row summing to 1.02";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "renewables.transition[1]");
    EXPECT_NE(std::string(e.what()).find("must sum to 1"), std::string::npos) << e.what();
  }
  Matrix negative = {{1.5, -0.5}, {0.5, 0.5}};
  EXPECT_THROW(RenewableChain({5, 5}, {1, 0}, {negative}), Error);
}

TEST(RenewableChain, RejectsReachableNegativeEnergyButNotUnreachable) {
  EXPECT_THROW(RenewableChain({10, 5}, {0, -20}, {{{0.5, 0.5}, {0.5, 0.5}}}), Error);
  // Level −20 is never reached: from p¹ = (1, 0) the chain stays at level 0.
  EXPECT_NO_THROW(RenewableChain({10, 5}, {0, -20}, {{{1, 0}, {0, 1}}}, {1, 0}));
}

}  // namespace
}  // namespace smg
