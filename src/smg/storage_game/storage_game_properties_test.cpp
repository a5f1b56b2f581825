// Properties of the storage game G1 over seeded random scenarios (issue 25): random
// populations (testing::random_population: 2-3 stages and levels, 2-5 groups of 1-4 users
// drawn from three types, θ or utility tables, ideal storage or random battery physics and
// own generation) with random and learned policies.
//
// In C++ rather than Hypothesis: both properties need what the Python module does not show
// and users never choose, the per-user expansion of a game (UserClasses::PerUser) and the
// battery's step and lottery per action; RapidCheck is not installed here, so the generator is
// a seed. Budget: SMG_PROPERTY_CASES seeds per property (default 40, the CI run;
// scripts/properties.sh runs 2000). A failing seed is printed with its scenario's shape: add
// it to kRegressionSeeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

constexpr double kTolerance = 1e-9;

// Seeds that once failed (none yet), run before the random ones.
const std::vector<std::uint64_t> kRegressionSeeds{};

std::vector<std::uint64_t> seeds(std::uint64_t offset) {
  std::uint64_t cases = 40;
  if (const char* v = std::getenv("SMG_PROPERTY_CASES")) cases = std::strtoull(v, nullptr, 10);
  std::vector<std::uint64_t> out = kRegressionSeeds;
  for (std::uint64_t k = 1; k <= cases; ++k) out.push_back(offset + k);
  return out;
}

std::string shape(const Scenario& s) {
  std::string text = fmt::format("{} stages, {} levels, {} users:", s.chain.stages(), s.chain.levels(), s.users.size());
  for (std::size_t u = 0; u < s.users.size(); ++u)
    text += fmt::format(" (D {}..{}, B 0..{}, C 0..{})", s.users.dmin[u], s.users.dmax[u], s.users.bmax[u],
                        s.users.cmax[u]);
  return text;
}

bool near(double a, double b) { return std::abs(a - b) <= kTolerance * std::max({1.0, std::abs(a), std::abs(b)}); }

// NashConv = Σ_i [V_i(BR_i, π_−i) − V_i(π)] is ≥ 0 for every user (a best response is at least
// as good as the policy itself), and the game on classes of identical users gives the same
// NashConv, values and best-response values as the per-user game, for both best-response
// classes (history tree, Markov MDP), on random and on learned policies.
TEST(StorageGameProperties, NashConvIsNotNegativeAndTheClassExpansionEqualsThePerUserOne) {
  for (const std::uint64_t seed : seeds(1000)) {
    const Scenario s = testing::random_population(seed, seed % 2 == 1);
    SCOPED_TRACE(fmt::format("seed {}: {}", seed, shape(s)));
    const StorageGame classes(s), users(s, UserClasses::PerUser);
    const std::vector<std::uint32_t> of = classes.user_classes();
    FictitiousPlayOptions learn;
    learn.iterations = 4;
    learn.seed = seed;
    for (const Policy& pc : {testing::random_policy(classes, seed + 7), fictitious_play(classes, learn).policy}) {
      const Policy pu = testing::per_user_copy(classes, users, pc);
      for (BestResponseClass method : {BestResponseClass::HistoryTree, BestResponseClass::MarkovMdp}) {
        NashConvOptions o;
        o.best_response = method;
        const NashConvResult nc = nash_conv(classes, pc, o), nu = nash_conv(users, pu, o);
        EXPECT_GE(nc.sum_over_users, -kTolerance * std::max(1.0, std::abs(nc.values[0])));
        EXPECT_TRUE(near(nc.sum_over_users, nu.sum_over_users)) << nc.sum_over_users << " vs " << nu.sum_over_users;
        EXPECT_TRUE(near(nc.mean_per_user, nu.mean_per_user)) << nc.mean_per_user << " vs " << nu.mean_per_user;
        for (std::size_t u = 0; u < users.users(); ++u) {
          EXPECT_GE(nu.best_response_values[u], nu.values[u] - kTolerance * std::max(1.0, std::abs(nu.values[u])))
              << "user " << u;
          EXPECT_TRUE(near(nc.values[of[u]], nu.values[u])) << "user " << u;
          EXPECT_TRUE(near(nc.best_response_values[of[u]], nu.best_response_values[u])) << "user " << u;
        }
      }
    }
  }
}

// Energy is conserved by the battery dynamics in expectation (docs/storage-game.md, "Dynamics"):
// for every user i and policy π, with b_1 the initial storage and b_{T+1} the storage after the
// last stage,
//   E[Σ_{t=1..T} (d_t + g_t − c_t − s_t − ℓ_t)] = E[b_{T+1}] − b_1,
// where d_t is bought, g_t own generation, c_t consumed, s_t own generation curtailed (neither
// consumed nor stored) and ℓ_t = (1 − η_c)·x_t + (1/η_d − 1)·y_t + λ·b_t the losses of charging
// x_t, delivering y_t and standing. It holds because the net flow f = d + g − c splits into
// x − y + s and the next level's lottery has mean β' = (1 − λ)·b + η_c·x − y/η_d = b + x − y − ℓ.
// ℓ is computed here from the physics, the flows from the game's steps, and E[b_{T+1}] by
// propagating the game's lotteries (StorageGame::transition, which every solver reads) and the
// renewable chain forward from (p¹, b_1).
TEST(StorageGameProperties, EnergyIsConservedByTheBatteryDynamicsInExpectation) {
  for (const std::uint64_t seed : seeds(5000)) {
    const Scenario s = testing::random_population(seed, seed % 4 != 0);
    SCOPED_TRACE(fmt::format("seed {}: {}", seed, shape(s)));
    const StorageGame game(s);
    FictitiousPlayOptions learn;
    learn.iterations = 4;
    learn.seed = seed;
    const RenewableChain& chain = game.chain();
    const int T = game.stages(), L = game.levels();
    for (const Policy& policy : {testing::random_policy(game, seed + 3), fictitious_play(game, learn).policy}) {
      for (std::size_t i = 0; i < game.classes(); ++i) {
        const StoragePhysics& p = game.physics(i);
        const int B = game.storage_levels(i);
        const int b1 = game.initial_storage(i);
        // mass[l·B + b]: Pr(ω^t = ω_l, b_t = b).
        std::vector<double> mass(static_cast<std::size_t>(L * B), 0.0);
        for (int l = 0; l < L; ++l) mass[static_cast<std::size_t>(l * B + b1)] = chain.initial()[static_cast<std::size_t>(l)];
        double flows = 0, final_storage = 0;
        for (int t = 0; t < T; ++t) {
          std::vector<double> next(mass.size(), 0.0);  // Pr(b_{t+1} = b | ω^t = ω_l), by (l, b)
          for (int l = 0; l < L; ++l)
            for (int b = 0; b < B; ++b) {
              const double m = mass[static_cast<std::size_t>(l * B + b)];
              if (m == 0) continue;
              const double g = game.own_generation(i, t, l);
              const double* pi = policy.probability.data() + game.probability_index(i, t, l, b);
              for (int k = 0; k < game.action_count(i, t, l, b); ++k) {
                if (pi[k] == 0) continue;
                const StorageAction a = game.action(i, t, l, b, k);
                const StorageStep& step = game.action_step(i, t, l, b, k);
                const double f = a.demand + g - a.consumption;
                ASSERT_NEAR(step.charge - step.discharge + step.curtailed, f, kTolerance)
                    << "t " << t << " l " << l << " b " << b << " d " << a.demand << " c " << a.consumption;
                const double lost = (1 - p.charge_efficiency) * step.charge +
                                    (1 / p.discharge_efficiency - 1) * step.discharge + p.standing_loss * b;
                flows += m * pi[k] * (f - step.curtailed - lost);
                const StorageTransition tr = game.transition(i, t, l, b, k);
                next[static_cast<std::size_t>(l * B + tr.low)] += m * pi[k] * (1 - tr.p_high);
                if (tr.p_high > 0) next[static_cast<std::size_t>(l * B + tr.low + 1)] += m * pi[k] * tr.p_high;
              }
            }
          if (t + 1 == T) {
            for (std::size_t j = 0; j < next.size(); ++j) final_storage += next[j] * static_cast<double>(j % B);
            break;
          }
          std::fill(mass.begin(), mass.end(), 0.0);
          for (int l = 0; l < L; ++l)
            for (int b = 0; b < B; ++b)
              for (int to = 0; to < L; ++to)
                mass[static_cast<std::size_t>(to * B + b)] += next[static_cast<std::size_t>(l * B + b)] *
                                                               chain.transition(t, l, to);
        }
        EXPECT_NEAR(flows, final_storage - b1, kTolerance * std::max(1.0, std::abs(flows)))
            << "class " << i << (game.ideal_storage(i) ? " (ideal storage)" : " (battery physics)");
      }
    }
  }
}

}  // namespace
}  // namespace smg
