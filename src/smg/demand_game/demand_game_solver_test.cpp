#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/leader/leader_payoff.hpp"

#include <gtest/gtest.h>
#include <bit>
#include <omp.h>

#include "smg/demand_game/shared_profile.hpp"
#include "smg/demand_game/stage_game.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

Scenario many_users(int count) {
  return parse_scenario(R"(
[renewables]
forecast = [100, 300, 200]
levels = [50, 0, -50]
transition = [[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.3, 0.6]]
initial = [0, 1, 0]
[pricing]
alpha = 200
beta = 60
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 1
penalty = 0.001
target = 10
[[users]]
count = )" + std::to_string(count) +
                            R"(
dmax = 4
theta = { distribution = "uniform", low = 0.5, high = 1.5, seed = 3 }
[[users]]
count = 300
dmin = 1
dmax = 6
theta = 1.1
)",
                        "many");
}

TEST(DemandGameSolver, ValuesTotalsAndPricesAgreeWithADirectComputation) {
  const Scenario s = many_users(700);
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  const std::size_t n = s.users.size();
  const std::vector<double> reach = s.chain.reach_probabilities();
  std::vector<double> values(n, 0.0);
  for (int k = 0; k < s.chain.stage_games(); ++k) {
    const StageOutcome& o = sol.outcomes[k];
    const double e = s.chain.energy(k / 3, k % 3);
    EXPECT_EQ(o.e, e);
    EXPECT_EQ(o.probability, reach[k]);
    std::vector<std::int32_t> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = sol.demand(k, i);
    const double D = static_cast<double>(StageGame::total(d));
    EXPECT_EQ(o.total_demand, D);
    const double price = s.pricing.price(D, k / 3, k % 3, e, n);
    EXPECT_NEAR(o.price, price, 1e-12);
    const StageGame g(s.users, s.pricing.coefficients(k / 3, k % 3, e, n));
    EXPECT_NEAR(*o.potential, g.potential(d), 1e-9 * std::abs(g.potential(d)));
    EXPECT_EQ(*o.ne_gap, g.ne_gap(d));
    for (std::size_t i = 0; i < n; ++i) values[i] += reach[k] * (s.users.theta[i] * d[i] - price * d[i]);
  }
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(sol.values[i], values[i], 1e-12) << "user " << i;
  EXPECT_EQ(*sol.ne_gap, 0.0);
}

TEST(DemandGameSolver, TotalsOnlyGivesTheSameTotalsAndLeaderPayoff) {
  const Scenario s = many_users(500);
  const DemandGameSolver solver(s);
  DemandGameOptions totals_only;
  totals_only.profiles = false;
  const DemandGameSolution full = solver.solve(s.pricing, {}), fast = solver.solve(s.pricing, totals_only);
  EXPECT_FALSE(fast.has_profiles());
  EXPECT_FALSE(fast.ne_gap);
  for (std::size_t k = 0; k < full.outcomes.size(); ++k)
    EXPECT_EQ(full.outcomes[k].total_demand, fast.outcomes[k].total_demand);
  EXPECT_EQ(expected_leader_payoff(*s.leader, full.outcomes), expected_leader_payoff(*s.leader, fast.outcomes));
}

TEST(DemandGameSolver, ResultDoesNotDependOnTheNumberOfThreads) {
  const Scenario s = many_users(20000);  // several evaluation blocks
  const DemandGameSolver solver(s);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const DemandGameSolution one = solver.solve(s.pricing, {});
  omp_set_num_threads(3);
  const DemandGameSolution three = solver.solve(s.pricing, {});
  omp_set_num_threads(threads);
  EXPECT_EQ(one.demands, three.demands);
  EXPECT_EQ(one.values, three.values);
  for (std::size_t k = 0; k < one.outcomes.size(); ++k)
    EXPECT_EQ(*one.outcomes[k].potential, *three.outcomes[k].potential);
  EXPECT_EQ(*one.expected_potential, *three.expected_potential);
}

// The solver's pass skips the exact gain of users clear of both best-response bounds;
// every stage game's gap must still be exactly StageGame::ne_gap of its profile, also
// far from equilibrium (FIP stopped after a few iterations) and with two-byte demands.
TEST(DemandGameSolver, NeGapOfEveryStageGameIsExactAlsoAwayFromEquilibrium) {
  Scenario s = many_users(5000);
  s.users.dmax.assign(s.users.size(), 300);
  s.users.cmax = s.users.dmax;
  const DemandGameSolver solver(s);
  DemandGameOptions fip;
  fip.solver = DemandSolverKind::Fip;
  fip.fip.max_iterations = 3;
  for (const DemandGameOptions& o : {DemandGameOptions{}, fip}) {
    const DemandGameSolution sol = solver.solve(s.pricing, o);
    ASSERT_EQ(sol.demands.bytes_per_demand(), 2u);
    double largest = 0;
    for (std::size_t k = 0; k < sol.outcomes.size(); ++k) {
      std::vector<std::int32_t> d(s.users.size());
      for (std::size_t i = 0; i < d.size(); ++i) d[i] = sol.demand(static_cast<int>(k), i);
      const StageGame g(s.users, {sol.outcomes[k].a, sol.outcomes[k].b});
      EXPECT_EQ(*sol.outcomes[k].ne_gap, g.ne_gap(d)) << sol.solver << ", stage game " << k;
      largest = std::max(largest, g.ne_gap(d));
    }
    EXPECT_EQ(*sol.ne_gap, largest);
    if (o.solver == DemandSolverKind::Fip) {
      EXPECT_GT(largest, 1e-3);  // far from equilibrium
    }
  }
}

// Found by the long property run (python/tests/test_properties.py): every user's θ = 0.5 lies
// exactly on a threshold, where the exact gain is 0 and rounding made it 4e-17. A tie is no
// gain; one unit off the equilibrium still is.
TEST(DemandGameSolver, ATieAtTheThresholdIsNoGainWhateverTheRounding) {
  const Scenario s = parse_scenario(R"(
[renewables]
forecast = [8]
levels = [1, 0]
transition = [["1/2", "1/2"], ["1/2", "1/2"]]
[pricing]
alpha = 2
beta = 1
gamma1 = 1
gamma2 = 1
[[users]]
theta = [0.5, 0.5, 0.5]
dmax = 2
[[users]]
theta = [0.5]
dmax = 1
[[users]]
theta = [0.5, 0.5]
dmax = 2
)",
                                    "tie.toml");
  const DemandGameSolver solver(s);
  const DemandGameSolution sol = solver.solve(s.pricing, {});
  EXPECT_EQ(*sol.ne_gap, 0.0);
  for (std::size_t k = 0; k < sol.outcomes.size(); ++k) {
    std::vector<std::int32_t> d(s.users.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = sol.demand(static_cast<int>(k), i);
    const StageGame g(s.users, {sol.outcomes[k].a, sol.outcomes[k].b});
    EXPECT_EQ(g.ne_gap(d), 0.0) << "stage game " << k;
    // Everyone at dmax (total 11) is no equilibrium: a user with 2 units gains about a ≈ 0.036 by one fewer.
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = s.users.dmax[i];
    EXPECT_GT(g.ne_gap(d), 1e-3) << "stage game " << k;
  }
}

TEST(DemandGameSolver, FipAndPotentialBothCertifyAndFipNeverBeatsTheMaximiser) {
  const Scenario s = many_users(40);
  const DemandGameSolver solver(s);
  const DemandGameSolution pot = solver.solve(s.pricing, {});
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    DemandGameOptions o;
    o.solver = DemandSolverKind::Fip;
    o.fip.seed = seed;
    const DemandGameSolution fip = solver.solve(s.pricing, o);
    ASSERT_TRUE(fip.fip && fip.fip->converged);
    EXPECT_LE(*fip.ne_gap, o.fip.tolerance);
    for (std::size_t k = 0; k < fip.outcomes.size(); ++k)
      EXPECT_LE(*fip.outcomes[k].potential, *pot.outcomes[k].potential + 1e-9) << "stage game " << k;
  }
}


// Across R "processes" (threads, tests/threaded_processes.hpp) the solution is the serial
// one bit for bit: every process's stage outcomes, NE gaps and potentials; the profile
// streamed to rank 0 and, gathered, rank 0's demands and values for every user, the others'
// none. 20,300 users: 5 blocks of the evaluation pass, so that with up to 5 processes every
// one has some (with 4 one has two, with 6 one has none).
TEST(DemandGameSolver, AcrossProcessesTheSolutionIsTheSerialOneBitForBit) {
  const Scenario s = many_users(20'000);
  const DemandGameSolution serial = DemandGameSolver(s).solve(s.pricing, {});
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  for (int R : {2, 3, 4, 6}) {  // 6: a process without users
    std::vector<DemandGameSolution> found(static_cast<std::size_t>(R));
    std::vector<std::byte> streamed;  // rank 0's stream_demands, then stream_values
    std::pair<std::int32_t, std::int32_t> range;
    testing::run_processes(R, [&](const ProcessGroup& group, int r) {
      DemandGameSolution& sol = found[static_cast<std::size_t>(r)];
      sol = DemandGameSolver(s, group).solve(s.pricing, {});
      EXPECT_TRUE(sol.profiles_shared() && sol.has_profiles());
      const auto got = demand_range(sol);
      if (r == 0) range = got;
      stream_demands(sol, [&](std::span<const std::byte> c) { streamed.insert(streamed.end(), c.begin(), c.end()); });
      stream_values(sol, [&](std::span<const double> c) {
        const auto* b = reinterpret_cast<const std::byte*>(c.data());
        streamed.insert(streamed.end(), b, b + c.size() * sizeof(double));
      });
      gather_profiles(sol);
    });
    // The stream is the serial run's bytes: demands as stored, stage-major, then the values.
    std::vector<std::byte> expected;
    serial.demands.visit([&](const auto* d) {
      const auto* b = reinterpret_cast<const std::byte*>(d);
      expected.insert(expected.end(), b, b + serial.demands.stage_games() * serial.demands.users() * sizeof(*d));
    });
    const auto* v = reinterpret_cast<const std::byte*>(serial.values.data());
    expected.insert(expected.end(), v, v + serial.values.size() * sizeof(double));
    EXPECT_TRUE(streamed == expected) << R << " processes";
    EXPECT_EQ(range, demand_range(serial));
    for (int r = 0; r < R; ++r) {
      SCOPED_TRACE(::testing::Message() << "process " << r << " of " << R);
      const DemandGameSolution& got = found[static_cast<std::size_t>(r)];
      ASSERT_EQ(got.outcomes.size(), serial.outcomes.size());
      for (std::size_t k = 0; k < got.outcomes.size(); ++k) {
        EXPECT_EQ(bits(got.outcomes[k].total_demand), bits(serial.outcomes[k].total_demand));
        EXPECT_EQ(bits(got.outcomes[k].price), bits(serial.outcomes[k].price));
        EXPECT_EQ(bits(*got.outcomes[k].potential), bits(*serial.outcomes[k].potential));
        EXPECT_EQ(bits(*got.outcomes[k].ne_gap), bits(*serial.outcomes[k].ne_gap));
      }
      EXPECT_EQ(bits(*got.ne_gap), bits(*serial.ne_gap));
      EXPECT_EQ(bits(*got.expected_potential), bits(*serial.expected_potential));
      if (r == 0) {
        ASSERT_TRUE(got.has_profiles());
        EXPECT_TRUE(got.demands == serial.demands);
        ASSERT_EQ(got.values.size(), serial.values.size());
        for (std::size_t i = 0; i < got.values.size(); ++i) ASSERT_EQ(bits(got.values[i]), bits(serial.values[i])) << i;
      } else {
        EXPECT_FALSE(got.has_profiles());
      }
    }
  }
}


// Tied units split inside a later block of the evaluation pass (4,096 users a block): the
// user at the cut is counted once, in its own block. 12,000 users of one θ, so that the
// maximiser takes some of their tied units; values and potentials against a direct sum.
TEST(DemandGameSolver, ATieSplitInALaterBlockCountsTheCutUserOnce) {
  Scenario s = many_users(10);
  Population& u = s.users;
  for (std::size_t i = 0; i < 12'000; ++i) {
    u.theta.push_back(1.1);
    u.dmin.push_back(0);
    u.dmax.push_back(4);
    u.bmax.push_back(0);
    u.cmax.push_back(4);
    u.initial_storage.push_back(0);
  }
  u.group_first.clear();
  u.group_keys.clear();
  u.group_lines.clear();
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  const std::size_t n = u.size();
  int later_cuts = 0;
  std::vector<double> values(n, 0.0);
  for (int k = 0; k < s.chain.stage_games(); ++k) {
    const StageOutcome& o = sol.outcomes[static_cast<std::size_t>(k)];
    const PotentialMaximiser::Threshold t = PotentialMaximiser(u).threshold({o.a, o.b});
    later_cuts += t.cut >= 4096 && t.cut < n;
    std::vector<std::int32_t> d(n);
    for (std::size_t i = 0; i < n; ++i) {
      d[i] = sol.demand(k, i);
      values[i] += o.probability * (u.theta[i] - o.price) * d[i];
    }
    EXPECT_NEAR(*o.potential, StageGame(u, {o.a, o.b}).potential(d), 1e-6 * std::abs(*o.potential)) << k;
  }
  EXPECT_GT(later_cuts, 0);
  for (std::size_t i = 0; i < n; ++i) ASSERT_NEAR(sol.values[i], values[i], 1e-9 * (1 + std::abs(values[i]))) << i;
}

// DemandGameOptions::certificate (the pricing search's every grid point): without a profile,
// every stage game's NE gap is the one the profile pass finds, bit for bit, and so StageGame::
// ne_gap of that profile, over a grid of prices: one and several evaluation blocks, users of one
// θ (tied units at the threshold), a time-of-use rule, and across processes.
TEST(DemandGameSolver, TheCertificateAloneIsEveryStageGamesNeGapOfItsProfile) {
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  DemandGameOptions certificate;
  certificate.profiles = false;
  certificate.certificate = true;
  auto check = [&](const Scenario& s, const PricingRule& rule, const DemandGameSolution& got) {
    const DemandGameSolution full = DemandGameSolver(s).solve(rule, {});
    EXPECT_FALSE(got.has_profiles());
    EXPECT_FALSE(got.expected_potential);
    ASSERT_TRUE(got.ne_gap);
    EXPECT_EQ(bits(*got.ne_gap), bits(*full.ne_gap));
    for (std::size_t k = 0; k < full.outcomes.size(); ++k) {
      std::vector<std::int32_t> d(s.users.size());
      for (std::size_t i = 0; i < d.size(); ++i) d[i] = full.demand(static_cast<int>(k), i);
      const StageGame g(s.users, {full.outcomes[k].a, full.outcomes[k].b});
      ASSERT_TRUE(got.outcomes[k].ne_gap);
      EXPECT_EQ(bits(*got.outcomes[k].ne_gap), bits(*full.outcomes[k].ne_gap)) << "stage game " << k;
      EXPECT_EQ(*got.outcomes[k].ne_gap, g.ne_gap(d)) << "stage game " << k;
      EXPECT_FALSE(got.outcomes[k].potential);
      EXPECT_EQ(got.outcomes[k].total_demand, full.outcomes[k].total_demand);
    }
  };
  Scenario time_of_use = many_users(700);
  time_of_use.pricing = parse_scenario(R"(
[renewables]
forecast = [100, 300, 200]
levels = [50, 0, -50]
transition = [[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.3, 0.6]]
[pricing]
rule = "time-of-use"
blocks = [[1, 1, 0.7], [2, 3, 1.1]]
[[users]]
theta = 1
dmax = 1
)",
                                       "tou")
                            .pricing;
  for (const Scenario& s : {many_users(700), many_users(20'000), time_of_use}) {
    const DemandGameSolver solver(s);
    for (double alpha : {20.0, 200.0, 2000.0})
      for (double beta : {6.0, 60.0, 120.0}) {
        SCOPED_TRACE(::testing::Message() << s.users.size() << " users, alpha " << alpha << ", beta " << beta);
        PricingRule rule = s.pricing;
        rule.alpha = alpha;
        rule.beta = beta;
        check(s, rule, solver.solve(rule, certificate));
      }
  }
  // Across processes every process has the serial certificate.
  const Scenario s = many_users(20'000);
  for (int R : {2, 3, 6})
    testing::run_processes(R, [&](const ProcessGroup& group, int) {
      const DemandGameSolution got = DemandGameSolver(s, group).solve(s.pricing, certificate);
      check(s, s.pricing, got);
    });
}

}  // namespace
}  // namespace smg
