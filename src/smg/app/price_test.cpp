#include "smg/app/price.hpp"

#include <gtest/gtest.h>

#include "smg/storage_game/nash_conv.hpp"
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

}  // namespace
}  // namespace smg
