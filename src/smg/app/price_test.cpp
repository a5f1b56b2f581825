#include "smg/app/price.hpp"

#include <gtest/gtest.h>

#include "smg/leader/storage_flat_tariff.hpp"
#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

Scenario tiny_storage_game(int stages) {
  testing::TinyGameSpec spec;
  spec.stages = stages;
  spec.levels = 3;
  return testing::tiny_scenario(7, spec);
}

// A path tree above 10^4 nodes (3^10 paths): the checkpoints use the Markov MDP, and the
// answer is certified once by the history tree, which equals an independent computation.
TEST(PriceOnTheStorageGame, LargeTreesStopOnTheMarkovMdpAndCertifyTheAnswerByTheTree) {
  const Scenario s = tiny_storage_game(10);
  app::PriceSettings settings;
  settings.alpha = {1.0};
  settings.beta = {1.0, 1.5};
  EXPECT_EQ(settings.storage_options(s).learning.nashconv_options.best_response, BestResponseClass::MarkovMdp);
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.storage);
  const StorageEquilibrium& best = r.storage->best;
  EXPECT_EQ(best.learning.nashconv.back().method.rfind("markov MDP", 0), 0u) << best.learning.nashconv.back().method;
  ASSERT_TRUE(best.tree_certificate);
  EXPECT_TRUE(best.tree_certificate->certificate);
  EXPECT_EQ(best.tree_certificate->method, BestResponseClass::HistoryTree);
  NashConvOptions tree;
  tree.best_response = BestResponseClass::HistoryTree;
  const NashConvResult direct = nash_conv(storage_game_at(s, best.pricing), best.learning.policy, tree);
  EXPECT_EQ(best.tree_certificate->mean_per_user, direct.mean_per_user);
  EXPECT_EQ(best.tree_certificate->sum_over_users, direct.sum_over_users);
  EXPECT_FALSE(r.bound) << "bound = auto: the tree certifies the answer";
  EXPECT_FALSE(r.bound_options);
}

// bound = information-relaxation: the answer's bound is the library's bound of its policy at its
// prices (the call smg evaluate makes), and, enumerated over all 3^10 paths, at least the exact
// history-tree NashConv; sampled, a statistical bound with the seed of the storage game.
TEST(PriceOnTheStorageGame, TheAnswersBoundIsTheBoundOfItsPolicyAndAtLeastTheTreeNashConv) {
  const Scenario s = tiny_storage_game(10);
  app::PriceSettings settings;
  settings.alpha = {1.0};
  settings.beta = {1.5};
  settings.lower.seed = 5;
  settings.bound = "information-relaxation";
  for (const std::int64_t samples : {std::int64_t{60'000}, std::int64_t{200}}) {
    settings.bound_samples = samples;
    const app::PriceResult r = app::price(s, settings);
    ASSERT_TRUE(r.storage);
    ASSERT_TRUE(r.bound);
    ASSERT_TRUE(r.bound_options);
    const StorageEquilibrium& best = r.storage->best;
    RelaxationBoundOptions options;
    options.samples = samples;
    options.seed = 5;
    const RelaxationBound direct =
        information_relaxation_bound(storage_game_at(s, best.pricing), best.learning.policy, options);
    EXPECT_EQ(r.bound->mean_per_user, direct.mean_per_user) << samples;
    EXPECT_EQ(r.bound->sum_over_users, direct.sum_over_users) << samples;
    EXPECT_EQ(r.bound->standard_error, direct.standard_error) << samples;
    EXPECT_EQ(r.bound_options->seed, 5u);
    ASSERT_TRUE(best.tree_certificate);  // the tree fits the node limit: both are there
    const double tree = best.tree_certificate->mean_per_user;
    if (samples >= 59'049) {
      EXPECT_TRUE(r.bound->exact);
      EXPECT_EQ(r.bound->paths, 59'049u);
      EXPECT_GE(r.bound->mean_per_user, tree - 1e-12);
    } else {
      EXPECT_FALSE(r.bound->exact);
      EXPECT_EQ(r.bound->paths, 200u);
      EXPECT_GE(r.bound->confidence_bound(), tree - 1e-12);
    }
  }
}

// bound = auto bounds the answer when its NashConv is no certificate: here the node limit keeps
// the tree out, and the checkpoints' Markov MDP is approximate with storage.
TEST(PriceOnTheStorageGame, AutoBoundsTheAnswerWhenNoTreeCertifiesIt) {
  const Scenario s = tiny_storage_game(4);
  app::PriceSettings settings;
  settings.alpha = {1.0};
  settings.beta = {1.0};
  settings.learn.node_limit = 10;  // 3^4 paths, more than 10 nodes
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.storage);
  const StorageEquilibrium& best = r.storage->best;
  ASSERT_FALSE(best.learning.nashconv.back().certificate) << best.learning.nashconv.back().method;
  EXPECT_FALSE(best.tree_certificate);
  ASSERT_TRUE(r.bound);
  EXPECT_TRUE(r.bound->exact) << "81 paths, at most bound_samples = 1000: every one";
  NashConvOptions tree;
  tree.best_response = BestResponseClass::HistoryTree;
  const NashConvResult exact = nash_conv(storage_game_at(s, best.pricing), best.learning.policy, tree);
  EXPECT_GE(r.bound->mean_per_user, exact.mean_per_user - 1e-12);
  // none: no bound.
  settings.bound = "none";
  EXPECT_FALSE(app::price(s, settings).bound);
}

// Bad bound settings are refused before any solving, naming the field.
TEST(PriceOnTheStorageGame, BadBoundSettingsAreRefusedNamingTheField) {
  const Scenario s = tiny_storage_game(3);
  const auto field_of = [&](auto change) {
    app::PriceSettings settings;
    settings.alpha = {1.0};
    settings.beta = {1.0};
    change(settings);
    try {
      app::price(s, settings);
    } catch (const SettingsError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field_of([](app::PriceSettings& p) { p.bound = "sometimes"; }), "bound");
  EXPECT_EQ(field_of([](app::PriceSettings& p) { p.bound_samples = 1; }), "bound_samples");
  EXPECT_EQ(field_of([](app::PriceSettings& p) { p.bound_penalty = "exact"; }), "bound_penalty");
  EXPECT_EQ(field_of([](app::PriceSettings& p) { p.bound_samples = 4'000'000'000'000; }), "bound_samples");
}

// A small tree: every checkpoint is the exact history tree, a certificate itself.
TEST(PriceOnTheStorageGame, SmallTreesStopOnTheHistoryTree) {
  const Scenario s = tiny_storage_game(3);
  app::PriceSettings settings;
  settings.alpha = {1.0};
  settings.beta = {1.0};
  EXPECT_EQ(settings.storage_options(s).learning.nashconv_options.best_response, BestResponseClass::Auto);
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.storage);
  EXPECT_TRUE(r.storage->best.learning.nashconv.back().certificate);
  EXPECT_FALSE(r.storage->best.tree_certificate);
  EXPECT_TRUE(r.storage->best_point().converged);
  // An explicit class is kept.
  settings.learn.nashconv = "markov";
  EXPECT_EQ(settings.storage_options(s).learning.nashconv_options.best_response, BestResponseClass::MarkovMdp);
  settings.learn.nashconv = "tree";
  EXPECT_EQ(settings.storage_options(tiny_storage_game(10)).learning.nashconv_options.best_response,
            BestResponseClass::HistoryTree);
}

// warm_start unset: each point starts from its neighbour with fp (and omd), from the uniform play
// with cce (docs/pricing.md: regret matching throws a warm start away); a value given is kept.
TEST(PriceOnTheStorageGame, WarmStartsAreFpsDefaultAndColdStartsCces) {
  const Scenario s = tiny_storage_game(3);
  app::PriceSettings settings;
  settings.alpha = {1.0, 1.2};
  settings.beta = {1.0, 1.5};
  settings.learn.iterations = 200;
  const auto starts = [&] {
    const app::PriceResult r = app::price(s, settings);
    EXPECT_TRUE(r.storage);
    std::vector<bool> warm;
    for (const StoragePricingPoint& p : r.storage->grid) warm.push_back(p.warm_start_from.has_value());
    EXPECT_EQ(r.storage->options.warm_start, settings.warm_start_resolved());
    return warm;
  };
  const std::vector<bool> from_neighbours{false, true, true, true}, cold(4, false);
  EXPECT_TRUE(settings.warm_start_resolved());
  EXPECT_EQ(starts(), from_neighbours);
  settings.learn.algorithm = "cce";
  EXPECT_FALSE(settings.warm_start_resolved());
  EXPECT_EQ(starts(), cold);
  settings.warm_start = true;
  EXPECT_EQ(starts(), from_neighbours);
  settings.learn.algorithm = "fp";
  settings.warm_start = false;
  EXPECT_EQ(starts(), cold);
}

// Utility tables (G2 cannot take them): the bills are held against the flat tariff at the
// revenue-neutral price of the storage game's equilibrium at the scenario's prices, Σ Pr·P·D /
// Σ Pr·D of that equilibrium (its revenue and energy enumerated over every joint outcome), and
// against each group's bill under the flat tariff (the users' MDP best responses to p̄).
TEST(PriceOnTheStorageGame, BillsAreHeldAgainstTheRevenueNeutralFlatPriceOfTheStorageEquilibrium) {
  testing::TinyGameSpec spec;  // dmin = 1: every group buys under flat (a zero flat bill allows no purchase)
  spec.levels = 3;
  spec.dmin = 1;
  const Scenario s = testing::tiny_scenario(7, spec);
  ASSERT_FALSE(s.users.linear_utility(0));
  app::PriceSettings settings;
  settings.alpha = {0.8, 1.2};
  settings.beta = {1.0, 1.5};
  settings.constraints.bill_increase_max = 0.5;
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.storage);
  ASSERT_TRUE(r.bills_flat_price);

  const StorageEquilibrium eq = solve_storage_equilibrium(s, s.pricing, settings.storage_options(s));
  const StorageGame game = storage_game_at(s, s.pricing);
  const double revenue = testing::brute_force_values(s, game, eq.learning.policy).revenue;
  Scenario unit = s;  // E[Σ_t D_t]: the revenue at a flat price of 1
  unit.pricing = flat_tariff_rule(s.chain.stages(), 1.0);
  const double energy = testing::brute_force_values(unit, storage_game_at(unit, unit.pricing), eq.learning.policy).revenue;
  EXPECT_NEAR(*r.bills_flat_price, revenue / energy, 1e-9 * revenue / energy);

  // Each group's bill under flat, and every point's check against (1 + x) times it.
  const StorageFlatTariff flat = storage_flat_tariff_response(s, *r.bills_flat_price);
  const std::vector<GroupBill>& bills = r.storage->options.flat_bills;
  ASSERT_EQ(bills.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(bills[k].total, flat.evaluation.bills[flat.class_of[k]]);
  for (const StoragePricingPoint& p : r.storage->grid) {
    ASSERT_EQ(p.checks.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(p.checks[k].name, "bill_increase_max[users[" + std::to_string(k) + "]]");
      EXPECT_DOUBLE_EQ(p.checks[k].limit, 1.5 * bills[k].total);
    }
  }
  for (const ConstraintCheck& c : r.storage->best_point().checks) EXPECT_TRUE(c.holds) << c.name;
  // A scenario's [baseline] flat_price is taken as it is.
  Scenario given = s;
  given.baseline_flat_price = 0.7;
  EXPECT_EQ(app::price(given, settings).bills_flat_price, 0.7);
}

}  // namespace
}  // namespace smg
