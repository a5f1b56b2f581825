// GeneralStageGame against brute force on tiny two-tier games: its best response is the argmax
// over D_i (ties to the smaller demand) and its NE gap is the largest unilateral gain of every
// pure profile, both computed here from the definition with the price written out again.
#include "smg/demand_game/general_stage_game.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "smg/util/random.hpp"

namespace smg {
namespace {

struct TinyGame {
  Population users;
  double a, b, threshold, a_high;
  // P(D) from its definition (docs/scenario-format.md): two lines meeting at D*.
  double price(std::int64_t D) const {
    const double d = static_cast<double>(D);
    return d <= threshold ? b + a * d : b + a * threshold + a_high * (d - threshold);
  }
  double payoff(std::size_t i, const std::vector<std::int32_t>& d) const {
    std::int64_t D = 0;
    for (std::int32_t x : d) D += x;
    return (users.theta[i] - price(D)) * d[i];
  }
  TwoTierPrice two_tier() const { return {a, b, threshold, a_high}; }
};

TinyGame random_tiny_game(Rng& rng) {
  TinyGame g;
  const auto n = static_cast<std::size_t>(rng.uniform_int(2, 3));
  const auto hi = static_cast<std::int32_t>(rng.uniform_int(2, 3));
  for (std::size_t i = 0; i < n; ++i) {
    g.users.theta.push_back(0.5 + 2.5 * rng.uniform01());
    g.users.dmin.push_back(0);
    g.users.dmax.push_back(hi);
  }
  g.a = 0.05 + rng.uniform01();
  g.b = rng.uniform01();
  g.threshold = static_cast<double>(rng.uniform_int(0, static_cast<std::int64_t>(n) * hi));
  g.a_high = 0.01 + 2 * rng.uniform01();  // above or below a: convex or concave
  return g;
}

// Every pure profile of the game, in lexicographic order.
std::vector<std::vector<std::int32_t>> all_profiles(const Population& users) {
  std::vector<std::vector<std::int32_t>> out{{}};
  for (std::size_t i = 0; i < users.size(); ++i) {
    std::vector<std::vector<std::int32_t>> next;
    for (const auto& p : out)
      for (std::int32_t x = users.dmin[i]; x <= users.dmax[i]; ++x) {
        next.push_back(p);
        next.back().push_back(x);
      }
    out = std::move(next);
  }
  return out;
}

// max over users and deviations of the gain, by enumeration.
double brute_force_gap(const TinyGame& g, const std::vector<std::int32_t>& d) {
  double gap = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double now = g.payoff(i, d);
    std::vector<std::int32_t> e = d;
    for (std::int32_t x = g.users.dmin[i]; x <= g.users.dmax[i]; ++x) {
      e[i] = x;
      gap = std::max(gap, g.payoff(i, e) - now);
    }
  }
  return gap;
}

TEST(GeneralStageGame, NeGapIsTheBruteForceLargestUnilateralGainOfEveryProfile) {
  Rng rng(2112);
  for (int trial = 0; trial < 200; ++trial) {
    const TinyGame g = random_tiny_game(rng);
    const GeneralStageGame game(g.users, g.two_tier());
    for (const auto& d : all_profiles(g.users))
      EXPECT_NEAR(game.ne_gap(d), brute_force_gap(g, d), 1e-12) << "trial " << trial;
  }
}

TEST(GeneralStageGame, BestResponseIsTheSmallestArgmaxOverTheRange) {
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const TinyGame g = random_tiny_game(rng);
    const GeneralStageGame game(g.users, g.two_tier());
    for (const auto& d : all_profiles(g.users))
      for (std::size_t i = 0; i < d.size(); ++i) {
        std::vector<std::int32_t> e = d;
        std::int32_t best = g.users.dmin[i];
        double best_value = -1e300;
        for (std::int32_t x = g.users.dmin[i]; x <= g.users.dmax[i]; ++x) {
          e[i] = x;
          if (g.payoff(i, e) > best_value + 1e-12) best = x, best_value = g.payoff(i, e);
        }
        std::int64_t others = 0;
        for (std::size_t j = 0; j < d.size(); ++j)
          if (j != i) others += d[j];
        const std::int32_t br = game.best_response(i, static_cast<double>(others));
        e[i] = br;
        EXPECT_NEAR(g.payoff(i, e), best_value, 1e-12) << "trial " << trial;
        EXPECT_LE(br, best) << "trial " << trial << ": of equally good demands the smaller";
      }
  }
}

TEST(GeneralStageGame, AnAffinePriceHasTheStageGamesGap) {
  // D* beyond every total: the two-tier price is b + a·D, the same as the study rule's.
  Rng rng(9);
  const TinyGame g = random_tiny_game(rng);
  const GeneralStageGame game(g.users, {g.a, g.b, 1e9, 5.0});
  TinyGame affine = g;
  affine.threshold = 1e9;
  for (const auto& d : all_profiles(g.users)) EXPECT_NEAR(game.ne_gap(d), brute_force_gap(affine, d), 1e-12);
}

}  // namespace
}  // namespace smg
