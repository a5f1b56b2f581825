#include "smg/storage_game/mdp_best_response.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "storage_test_games.hpp"

namespace smg {
namespace {

// Value of a pure policy of user i in its MDP (docs/model.md 4.5), by enumerating renewable paths.
double mdp_policy_value(const Scenario& s, const StorageGame& game, std::size_t i, const std::vector<double>& belief,
                        const std::vector<std::int32_t>& actions) {
  const int L = game.levels(), B = game.storage_levels(i);
  const std::size_t n = game.users();
  std::function<double(int, int, int)> go = [&](int t, int l, int b) {
    const StorageAction a = game.action(i, b, actions[static_cast<std::size_t>((t * L + l) * B + b)]);
    const double e = s.chain.energy(t, l);
    const StageCoefficients k = s.pricing.coefficients(e, n);
    double v = s.users.utility(i, a.consumption) -
               (k.a * (a.demand + belief[static_cast<std::size_t>(t * L + l)]) + k.b) * a.demand;
    if (t + 1 < game.stages())
      for (int to = 0; to < L; ++to) v += s.chain.transition(t, l, to) * go(t + 1, to, b + a.demand - a.consumption);
    return v;
  };
  double v = 0;
  for (int l = 0; l < L; ++l) v += s.chain.initial()[l] * go(0, l, s.users.initial_storage[i]);
  return v;
}

TEST(MdpBestResponse, EqualsTheBestOfAllPurePoliciesOnTinyInstances) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {2, 2, 2, 0, 1, 1, 2, seed % 3 != 0, seed % 2 == 0});
    const StorageGame game(s);
    Rng rng(seed);
    const std::size_t i = seed % 2;
    std::vector<double> belief;
    for (int k = 0; k < game.stages() * game.levels(); ++k) belief.push_back(2 * rng.uniform01());
    const int B = game.storage_levels(i);
    const std::size_t states = static_cast<std::size_t>(game.stages() * game.levels() * B);
    std::vector<std::int32_t> mdp(states);
    MdpWorkspace work;
    const double value = mdp_best_response(game, i, belief.data(), mdp.data(), work);
    EXPECT_NEAR(value, mdp_policy_value(s, game, i, belief, mdp), 1e-12);
    std::vector<std::int32_t> actions(states, 0);
    double best = -1e300;
    std::size_t policies = 0;
    for (;;) {
      best = std::max(best, mdp_policy_value(s, game, i, belief, actions));
      ++policies;
      std::size_t j = 0;
      for (; j < states; ++j) {
        if (++actions[j] < game.action_count(i, static_cast<int>(j % static_cast<std::size_t>(B)))) break;
        actions[j] = 0;
      }
      if (j == states) break;
    }
    EXPECT_EQ(policies, 20736u);  // (3 actions at b = 0 · 4 at b = 1)^(2 stages · 2 levels)
    EXPECT_NEAR(value, best, 1e-12) << "seed " << seed;
  }
}

TEST(MdpBestResponse, AllUsersAtOnceEqualsOneByOne) {
  const Scenario s = testing::tiny_scenario(4, {4, 3, 3, 1, 3, 2, 5, true, false});
  const StorageGame game(s);
  const std::size_t S = static_cast<std::size_t>(game.stages() * game.levels());
  std::vector<double> beliefs;
  Rng rng(3);
  for (std::size_t k = 0; k < game.classes() * S; ++k) beliefs.push_back(6 * rng.uniform01());
  PurePolicy all;
  const std::vector<double> values = mdp_best_responses(game, beliefs, all);
  for (std::size_t i = 0; i < game.classes(); ++i) {
    std::vector<std::int32_t> one(S * static_cast<std::size_t>(game.storage_levels(i)));
    MdpWorkspace work;
    EXPECT_EQ(values[i], mdp_best_response(game, i, beliefs.data() + i * S, one.data(), work));
    EXPECT_TRUE(std::equal(one.begin(), one.end(),
                           all.action.begin() + static_cast<std::ptrdiff_t>(game.state_index(i, 0, 0, 0))));
  }
}

}  // namespace
}  // namespace smg
