#include "smg/storage_game/mdp_best_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "storage_test_games.hpp"

namespace smg {
namespace {

// Value of a pure policy of user i in its MDP (docs/model.md 4.5), by enumerating renewable paths and
// the storage lotteries of the documented battery dynamics (tests' reference_step).
double mdp_policy_value(const Scenario& s, const StorageGame& game, std::size_t i, const std::vector<double>& belief,
                        const std::vector<std::int32_t>& actions) {
  const int L = game.levels(), B = game.storage_levels(i);
  const std::size_t n = game.users();
  const StoragePhysics& physics = s.users.storage_physics(i);
  std::function<double(int, int, int)> go = [&](int t, int l, int b) {
    const StorageAction a = game.action(i, t, l, b, actions[static_cast<std::size_t>((t * L + l) * B + b)]);
    const double e = s.chain.energy(t, l);
    const StageCoefficients k = s.pricing.coefficients(t, l, e, n);
    const auto step = testing::reference_step(physics, b, s.users.bmax[i], a.demand, a.consumption,
                                              testing::reference_generation(physics, t, e));
    if (!step) throw std::logic_error("infeasible action");
    double v = s.users.utility(i, a.consumption) - step->cost -
               (k.a * (a.demand + belief[static_cast<std::size_t>(t * L + l)]) + k.b) * a.demand;
    const double low = std::floor(step->next + 1e-9), high = step->next - low > 1e-9 ? step->next - low : 0.0;
    if (t + 1 < game.stages())
      for (int to = 0; to < L; ++to) {
        const double q = s.chain.transition(t, l, to);
        v += q * (1 - high) * go(t + 1, to, static_cast<int>(low));
        if (high > 0) v += q * high * go(t + 1, to, static_cast<int>(low) + 1);
      }
    return v;
  };
  double v = 0;
  for (int l = 0; l < L; ++l) v += s.chain.initial()[l] * go(0, l, s.users.initial_storage[i]);
  return v;
}

// max over every pure Markov policy of user i (odometer over its states' actions).
double best_pure_policy_value(const Scenario& s, const StorageGame& game, std::size_t i,
                              const std::vector<double>& belief, std::size_t* policies) {
  const int B = game.storage_levels(i);
  const std::size_t states = static_cast<std::size_t>(game.stages() * game.levels() * B);
  std::vector<std::int32_t> actions(states, 0);
  double best = -1e300;
  for (*policies = 0;;) {
    best = std::max(best, mdp_policy_value(s, game, i, belief, actions));
    ++*policies;
    std::size_t j = 0;
    for (; j < states; ++j) {
      const int t = static_cast<int>(j) / (game.levels() * B), l = static_cast<int>(j) / B % game.levels();
      if (++actions[j] < game.action_count(i, t, l, static_cast<int>(j % static_cast<std::size_t>(B)))) break;
      actions[j] = 0;
    }
    if (j == states) break;
  }
  return best;
}

TEST(MdpBestResponse, EqualsTheBestOfAllPurePoliciesOnTinyInstances) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {2, 2, 2, 0, 1, 1, 2, seed % 3 != 0, seed % 2 == 0});
    const StorageGame game(s, UserClasses::PerUser);
    Rng rng(seed);
    const std::size_t i = seed % 2;
    std::vector<double> belief;
    for (int k = 0; k < game.stages() * game.levels(); ++k) belief.push_back(2 * rng.uniform01());
    std::vector<std::int32_t> mdp(static_cast<std::size_t>(game.stages() * game.levels() * game.storage_levels(i)));
    MdpWorkspace work;
    const double value = mdp_best_response(game, i, belief.data(), mdp.data(), work);
    EXPECT_NEAR(value, mdp_policy_value(s, game, i, belief, mdp), 1e-12);
    std::size_t policies = 0;
    const double best = best_pure_policy_value(s, game, i, belief, &policies);
    EXPECT_EQ(policies, 20736u);  // (3 actions at b = 0 · 4 at b = 1)^(2 stages · 2 levels)
    EXPECT_NEAR(value, best, 1e-12) << "seed " << seed;
  }
}

// Battery physics (random losses, limits, costs, own generation): b' is a lottery and the
// feasible actions depend on (t, e); backward induction stays exact.
TEST(MdpBestResponse, EqualsTheBestOfAllPurePoliciesWithRandomTransitions) {
  std::size_t checked = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    testing::TinyGameSpec spec{2, 2, 2, 0, 1, 1, 2, seed % 3 != 0, seed % 2 == 0};
    spec.random_battery = true;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s, UserClasses::PerUser);
    Rng rng(seed);
    for (std::size_t i = 0; i < game.classes(); ++i) {  // user 1 also has own generation
      ASSERT_FALSE(game.ideal_storage(i));
      std::vector<double> belief;
      for (int k = 0; k < game.stages() * game.levels(); ++k) belief.push_back(2 * rng.uniform01());
      std::vector<std::int32_t> mdp(static_cast<std::size_t>(game.stages() * game.levels() * game.storage_levels(i)));
      MdpWorkspace work;
      const double value = mdp_best_response(game, i, belief.data(), mdp.data(), work);
      EXPECT_NEAR(value, mdp_policy_value(s, game, i, belief, mdp), 1e-12);
      std::size_t policies = 0;
      EXPECT_NEAR(value, best_pure_policy_value(s, game, i, belief, &policies), 1e-12) << "seed " << seed;
      checked += policies;
    }
  }
  EXPECT_GT(checked, 10000u);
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
