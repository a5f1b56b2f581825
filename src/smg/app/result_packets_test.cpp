#include "smg/app/result_packets.hpp"

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/price_files.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg::app {
namespace {

// Every field is packed, so packing what was unpacked gives the same bytes (padding bytes of the
// aggregates packed whole are copied with them); the checks beside it read fields a writer shows.
template <class Pack, class Unpack>
void expect_round_trip(const std::vector<std::byte>& packed, Pack pack_again, Unpack unpack) {
  const auto back = unpack(packed);
  EXPECT_TRUE(pack_again(back) == packed) << "repacked bytes differ";
}

std::string price_document(const Scenario& s, const PriceResult& r) {
  return price_json(s, r, Json(nullptr)).dump(2) + price_table(s, r);
}

TEST(ResultPackets, APriceResultOfTheDemandGameComesBackWithEveryField) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  PriceSettings settings;
  settings.alpha = {18.0, 20.0, 22.0};
  settings.beta = {19.0, 21.0};
  settings.refine = "nelder-mead";
  settings.refine_max_evaluations = 12;
  settings.constraints.price_cap = 1e6;
  settings.compare = true;
  const PriceResult r = price(s, settings);
  const std::vector<std::byte> packed = pack_price_result(r);
  expect_round_trip(packed, pack_price_result, unpack_price_result);
  const PriceResult back = unpack_price_result(packed);
  EXPECT_EQ(price_document(s, back), price_document(s, r));
  ASSERT_TRUE(back.search.best_solution && r.search.best_solution);
  EXPECT_TRUE(back.search.best_solution->demands == r.search.best_solution->demands);
  ASSERT_EQ(back.search.best_solution->values.size(), s.users.size());
  for (std::size_t i = 0; i < s.users.size(); ++i)
    EXPECT_EQ(back.search.best_solution->values[i], r.search.best_solution->values[i]);
  ASSERT_TRUE(back.refinement && back.refinement->demand);
  EXPECT_EQ(back.refinement->search.trace.size(), r.refinement->search.trace.size());
  EXPECT_EQ(back.comparison.size(), r.comparison.size());
  EXPECT_EQ(back.search.seconds, r.search.seconds);

  // The exact search's result too.
  PriceSettings exact;
  exact.search = "exact";
  exact.exact_max_boxes = 50;
  const PriceResult x = price(s, exact);
  const std::vector<std::byte> packed_exact = pack_price_result(x);
  expect_round_trip(packed_exact, pack_price_result, unpack_price_result);
  EXPECT_EQ(price_document(s, unpack_price_result(packed_exact)), price_document(s, x));
}

TEST(ResultPackets, StorageGameResultsComeBackWithEveryField) {
  testing::TinyGameSpec spec;
  spec.stages = 3;
  spec.levels = 3;
  const Scenario s = testing::tiny_scenario(7, spec);
  PriceSettings settings;
  settings.alpha = {1.0};
  settings.beta = {1.0, 1.5};
  const PriceResult r = price(s, settings);
  ASSERT_TRUE(r.storage);
  const std::vector<std::byte> packed = pack_price_result(r);
  expect_round_trip(packed, pack_price_result, unpack_price_result);
  EXPECT_EQ(price_document(s, unpack_price_result(packed)), price_document(s, r));

  LearnSettings learning;
  learning.iterations = 30;
  learning.bound = "information-relaxation";
  const LearnResult l = learn(s, learning);
  const std::vector<std::byte> packed_learning = pack_learn_result(l);
  const LearnResult back = unpack_learn_result(packed_learning, storage_game(s));
  EXPECT_TRUE(pack_learn_result(back) == packed_learning);
  EXPECT_EQ(back.learning.policy.probability, l.learning.policy.probability);
  ASSERT_TRUE(back.bound);
  EXPECT_EQ(back.bound->gains, l.bound->gains);
  EXPECT_EQ(back.evaluation.values, l.evaluation.values);

  EvaluateSettings evaluating;
  evaluating.method = "montecarlo";
  evaluating.samples = 500;
  const EvaluateResult e = evaluate(back.game, back.learning.policy, evaluating);
  const std::vector<std::byte> packed_evaluation = pack_evaluate_result(e);
  expect_round_trip(packed_evaluation, pack_evaluate_result, unpack_evaluate_result);
  const EvaluateResult e2 = unpack_evaluate_result(packed_evaluation);
  ASSERT_TRUE(e2.nashconv);
  EXPECT_EQ(e2.nashconv->values, e.nashconv->values);
  EXPECT_EQ(e2.evaluation.leader_standard_error, e.evaluation.leader_standard_error);
}

TEST(ResultPackets, BytesOfAnotherKindOrCutShortAreRefusedWithAMessage) {
  EvaluateResult e;
  e.evaluation.values = {1.0, 2.0};
  const std::vector<std::byte> packed = pack_evaluate_result(e);
  try {
    (void)unpack_price_result(packed);
    ADD_FAILURE() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("not a packed smg PriceResult"), std::string::npos) << error.what();
  }
  EXPECT_THROW((void)unpack_evaluate_result(std::span(packed).first(5)), Error);
  EXPECT_ANY_THROW((void)unpack_evaluate_result(std::span(packed).first(packed.size() - 1)));
}

}  // namespace
}  // namespace smg::app
