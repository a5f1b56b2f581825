#include "smg/storage_game/result_packets.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/no_regret.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

// A field added to these results must be packed (result_packets.cpp) and compared below.
static_assert(sizeof(StorageLearning) == 560, "StorageLearning changed: pack its new field and compare it here");
static_assert(sizeof(ProfileEvaluation) == 280, "ProfileEvaluation changed: pack its new field and compare it here");

template <class T>
T round_trip(const T& value) {
  PacketWriter out;
  pack(out, value);
  PacketReader in(out.bytes());
  T back;
  unpack(in, back);
  EXPECT_TRUE(in.done());
  return back;
}

/// Bit for bit (NaN included): what a process unpacks is what another packed.
void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  if (!a.empty()) {
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  }
}

void expect_same(const StorageLearning& a, const StorageLearning& b) {
  EXPECT_EQ(a.algorithm, b.algorithm);
  EXPECT_EQ(a.solver, b.solver);
  EXPECT_EQ(a.variant, b.variant);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.time_limit_reached, b.time_limit_reached);
  expect_same_bits(a.policy.probability, b.policy.probability);
  expect_same_bits(a.beliefs, b.beliefs);
  EXPECT_EQ(a.checkpoints, b.checkpoints);
  EXPECT_EQ(a.schedule, b.schedule);
  ASSERT_EQ(a.nashconv.size(), b.nashconv.size());
  for (std::size_t k = 0; k < a.nashconv.size(); ++k) {
    EXPECT_EQ(a.nashconv[k].iteration, b.nashconv[k].iteration);
    EXPECT_EQ(a.nashconv[k].sum_over_users, b.nashconv[k].sum_over_users);
    EXPECT_EQ(a.nashconv[k].mean_per_user, b.nashconv[k].mean_per_user);
    EXPECT_EQ(a.nashconv[k].method, b.nashconv[k].method);
    EXPECT_EQ(a.nashconv[k].certificate, b.nashconv[k].certificate);
  }
  EXPECT_EQ(a.certificate, b.certificate);
  ASSERT_EQ(a.cce_gap.size(), b.cce_gap.size());
  for (std::size_t k = 0; k < a.cce_gap.size(); ++k) {
    EXPECT_EQ(a.cce_gap[k].iteration, b.cce_gap[k].iteration);
    EXPECT_EQ(a.cce_gap[k].sum_over_users, b.cce_gap[k].sum_over_users);
    EXPECT_EQ(a.cce_gap[k].mean_per_user, b.cce_gap[k].mean_per_user);
    EXPECT_EQ(a.cce_gap[k].max_per_user, b.cce_gap[k].max_per_user);
    EXPECT_EQ(a.cce_gap[k].method, b.cce_gap[k].method);
    EXPECT_EQ(a.cce_gap[k].certificate, b.cce_gap[k].certificate);
  }
  ASSERT_EQ(a.cce_gap_bound.has_value(), b.cce_gap_bound.has_value());
  if (a.cce_gap_bound) {
    static_assert(sizeof(RelaxationBound) == 216, "RelaxationBound changed: pack its new field and compare it here");
    const RelaxationBound &x = *a.cce_gap_bound, &y = *b.cce_gap_bound;
    expect_same_bits(x.gains, y.gains);
    expect_same_bits(x.gain_standard_errors, y.gain_standard_errors);
    expect_same_bits(x.relaxed_values, y.relaxed_values);
    expect_same_bits(x.values, y.values);
    EXPECT_EQ(x.sum_over_users, y.sum_over_users);
    EXPECT_EQ(x.mean_per_user, y.mean_per_user);
    EXPECT_EQ(x.standard_error, y.standard_error);
    EXPECT_EQ(x.paths, y.paths);
    EXPECT_EQ(x.seed, y.seed);
    EXPECT_EQ(x.exact, y.exact);
    EXPECT_EQ(x.penalty, y.penalty);
    EXPECT_EQ(x.bounds, y.bounds);
    EXPECT_EQ(x.seconds, y.seconds);
  }
  ASSERT_EQ(a.traces.size(), b.traces.size());
  for (std::size_t k = 0; k < a.traces.size(); ++k) {
    EXPECT_EQ(a.traces[k].state.class_index, b.traces[k].state.class_index);
    EXPECT_EQ(a.traces[k].state.t, b.traces[k].state.t);
    EXPECT_EQ(a.traces[k].state.level, b.traces[k].state.level);
    EXPECT_EQ(a.traces[k].state.b, b.traces[k].state.b);
    ASSERT_EQ(a.traces[k].actions.size(), b.traces[k].actions.size());
    for (std::size_t j = 0; j < a.traces[k].actions.size(); ++j) {
      EXPECT_EQ(a.traces[k].actions[j].demand, b.traces[k].actions[j].demand);
      EXPECT_EQ(a.traces[k].actions[j].consumption, b.traces[k].actions[j].consumption);
    }
    EXPECT_EQ(a.traces[k].probabilities, b.traces[k].probabilities);
  }
  EXPECT_EQ(a.sharded, b.sharded);
  EXPECT_EQ(a.first_class, b.first_class);
  EXPECT_EQ(a.last_class, b.last_class);
  EXPECT_EQ(a.seconds, b.seconds);
  EXPECT_EQ(a.nashconv_seconds, b.nashconv_seconds);
}

// A learning run of each certificate (NashConv from FP, the CCE gap from no-regret learning)
// with traces and checkpoints comes back field by field.
TEST(ResultPackets, ALearningRunComesBackWhole) {
  const Scenario s = testing::tiny_scenario(5, {3, 2, 2, 0, 2, 1, 3, false, false});
  const StorageGame game(s);
  FictitiousPlayOptions fp;
  fp.iterations = 40;
  fp.checkpoint_every = 10;
  fp.tracked = default_tracked_states(game);
  const StorageLearning learned = fictitious_play(game, fp);
  ASSERT_FALSE(learned.traces.empty());
  ASSERT_FALSE(learned.nashconv.empty());
  ASSERT_FALSE(learned.beliefs.empty());
  expect_same(round_trip(learned), learned);

  NoRegretOptions cce;
  cce.iterations = 30;
  const StorageLearning regret = no_regret_learning(game, cce);
  ASSERT_FALSE(regret.cce_gap.empty());
  EXPECT_FALSE(regret.cce_gap_bound);
  expect_same(round_trip(regret), regret);
  // With the bound on its CCE gap, sampled (a seed, standard errors).
  RelaxationBoundOptions bound;
  bound.penalty = RelaxationPenalty::None;
  bound.paths = RelaxationPaths::Sample;
  bound.samples = 50;
  bound.seed = 9;
  cce.cce_gap_bound = bound;
  const StorageLearning bounded = no_regret_learning(game, cce);
  ASSERT_TRUE(bounded.cce_gap_bound);
  EXPECT_EQ(bounded.cce_gap_bound->bounds, kCceGapCertificate);
  EXPECT_FALSE(bounded.cce_gap_bound->exact);
  expect_same(round_trip(bounded), bounded);
}

// An evaluation of each kind comes back field by field: exact (no standard errors) and Monte
// Carlo (standard errors, sampling).
TEST(ResultPackets, AnEvaluationComesBackWhole) {
  const Scenario s = testing::tiny_scenario(6, {3, 2, 2, 0, 2, 1, 3, false, false});
  const StorageGame game(s);
  const Policy policy = testing::random_policy(game, 6);
  for (EvaluationMethod method : {EvaluationMethod::PathTree, EvaluationMethod::MonteCarlo}) {
    EvaluationOptions options;
    options.method = method;
    options.samples = 500;
    const ProfileEvaluation e = evaluate_profile(game, policy, options);
    const ProfileEvaluation back = round_trip(e);
    EXPECT_EQ(back.method, e.method);
    EXPECT_EQ(back.exact, e.exact);
    expect_same_bits(back.values, e.values);
    expect_same_bits(back.value_standard_errors, e.value_standard_errors);
    ASSERT_EQ(e.bills.size(), game.classes());
    expect_same_bits(back.bills, e.bills);
    expect_same_bits(back.bill_standard_errors, e.bill_standard_errors);
    EXPECT_EQ(back.leader_payoff, e.leader_payoff);
    EXPECT_EQ(back.leader_standard_error, e.leader_standard_error);
    ASSERT_EQ(back.stages.size(), e.stages.size());
    for (std::size_t k = 0; k < e.stages.size(); ++k) {
      EXPECT_EQ(back.stages[k].t, e.stages[k].t);
      EXPECT_EQ(back.stages[k].level, e.stages[k].level);
      EXPECT_EQ(back.stages[k].e, e.stages[k].e);
      EXPECT_EQ(back.stages[k].probability, e.stages[k].probability);
      EXPECT_EQ(back.stages[k].total_demand, e.stages[k].total_demand);
      EXPECT_EQ(back.stages[k].price, e.stages[k].price);
    }
    EXPECT_EQ(back.sales.revenue, e.sales.revenue);
    EXPECT_EQ(back.sales.surplus, e.sales.surplus);
    EXPECT_EQ(back.sales.controllable, e.sales.controllable);
    EXPECT_EQ(back.sales.spread, e.sales.spread);
    EXPECT_EQ(back.sales_standard_errors.has_value(), e.sales_standard_errors.has_value());
    if (e.sales_standard_errors) {
      EXPECT_EQ(back.sales_standard_errors->revenue, e.sales_standard_errors->revenue);
    }
    EXPECT_EQ(back.nodes, e.nodes);
    EXPECT_EQ(back.sampling.chosen, e.sampling.chosen);
    EXPECT_EQ(back.sampling.relative_error, e.sampling.relative_error);
    EXPECT_EQ(back.sampling.max_samples, e.sampling.max_samples);
    EXPECT_EQ(back.sampling.reached, e.sampling.reached);
    EXPECT_EQ(back.seconds, e.seconds);
    if (method == EvaluationMethod::MonteCarlo) {
      EXPECT_FALSE(e.value_standard_errors.empty());
    }
  }
}

}  // namespace
}  // namespace smg
