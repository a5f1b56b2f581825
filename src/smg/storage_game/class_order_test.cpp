// FP + MDP does not depend on how the classes are numbered: a population whose users come in
// another order forms the same classes in another order, and learns the same profile class by
// class (the same bytes), in both variants. The sampled variant's storage lotteries draw from a
// stream per class keyed by the class's parameters (StorageGame::stream_key), not its number;
// the beliefs' totals over classes are sums of whole demands (exact) in the sampled variant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/util/random.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

using testing::tiny_scenario;
using testing::TinyGameSpec;

/// `s` with its users in the order `users` (indices into s.users, repeats allowed).
Scenario reordered(const Scenario& s, const std::vector<std::size_t>& users) {
  Scenario out = s;
  const Population& u = s.users;
  Population& p = out.users;
  for (auto* v : {&p.theta}) v->clear();
  for (auto* v : {&p.dmin, &p.dmax, &p.bmax, &p.cmax, &p.initial_storage, &p.utility_index, &p.physics_index})
    v->clear();
  for (std::size_t i : users) {
    p.theta.push_back(u.theta[i]);
    p.dmin.push_back(u.dmin[i]);
    p.dmax.push_back(u.dmax[i]);
    p.bmax.push_back(u.bmax[i]);
    p.cmax.push_back(u.cmax[i]);
    p.initial_storage.push_back(u.initial_storage[i]);
    if (!u.utility_index.empty()) p.utility_index.push_back(u.utility_index[i]);
    if (!u.physics_index.empty()) p.physics_index.push_back(u.physics_index[i]);
  }
  return out;
}

/// Users 0..n−1 of `s`, user i repeated members[i] times, classes in the order `order`.
Scenario with_classes(const Scenario& s, const std::vector<std::int64_t>& members,
                      const std::vector<std::size_t>& order) {
  std::vector<std::size_t> users;
  for (std::size_t i : order) users.insert(users.end(), static_cast<std::size_t>(members[i]), i);
  return reordered(s, users);
}

/// Class c of `game` (built with the classes in `order`) is original user order[c].
std::vector<std::size_t> class_of_user(const std::vector<std::size_t>& order) {
  std::vector<std::size_t> out(order.size());
  for (std::size_t c = 0; c < order.size(); ++c) out[order[c]] = c;
  return out;
}

void expect_same_profile(const StorageGame& a, const StorageGame& b, const std::vector<std::size_t>& order_a,
                         const std::vector<std::size_t>& order_b, const StorageLearning& ra,
                         const StorageLearning& rb) {
  const std::vector<std::size_t> ca = class_of_user(order_a), cb = class_of_user(order_b);
  const std::size_t S = static_cast<std::size_t>(a.stages() * a.levels());
  for (std::size_t user = 0; user < ca.size(); ++user) {
    const std::size_t i = ca[user], j = cb[user];
    ASSERT_EQ(a.count(i), b.count(j));
    ASSERT_EQ(a.stream_key(i), b.stream_key(j));
    ASSERT_EQ(a.class_probabilities(i), b.class_probabilities(j));
    const double* pa = ra.policy.probability.data() + a.probability_index(i, 0, 0, 0);
    const double* pb = rb.policy.probability.data() + b.probability_index(j, 0, 0, 0);
    EXPECT_TRUE(std::equal(pa, pa + a.class_probabilities(i), pb)) << "the policy of user " << user << "'s class";
    EXPECT_TRUE(std::equal(ra.beliefs.begin() + static_cast<std::ptrdiff_t>(i * S),
                           ra.beliefs.begin() + static_cast<std::ptrdiff_t>((i + 1) * S),
                           rb.beliefs.begin() + static_cast<std::ptrdiff_t>(j * S)))
        << "the beliefs of user " << user << "'s class";
  }
}

TinyGameSpec lossy_spec(std::size_t users) {
  TinyGameSpec spec;
  spec.users = users;
  spec.stages = 3;
  spec.levels = 2;
  spec.bmax = 2;
  spec.random_battery = true;  // storage lotteries: the sampled variant draws
  return spec;
}

FictitiousPlayOptions options(FictitiousPlayVariant variant, FictitiousPlayAveraging averaging) {
  FictitiousPlayOptions o;
  o.variant = variant;
  o.averaging = averaging;
  o.iterations = 40;
  o.seed = 5;
  o.checkpoint_every = 0;
  o.policy_step_exponent = o.belief_step_exponent = 0.8;
  return o;
}

// Two classes: a sum over them is the same in either order (IEEE addition commutes), so the
// NashConv and U of the two runs have the same bytes too.
TEST(ClassOrder, TwoClassesInEitherOrderLearnTheSameProfileNashConvAndU) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario base = tiny_scenario(seed, lossy_spec(2));
    const std::vector<std::int64_t> members{3, 5};
    const std::vector<std::size_t> forward{0, 1}, backward{1, 0};
    const StorageGame a(with_classes(base, members, forward)), b(with_classes(base, members, backward));
    ASSERT_EQ(a.classes(), 2u);
    for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected})
      for (FictitiousPlayAveraging averaging :
           {FictitiousPlayAveraging::PerState, FictitiousPlayAveraging::ReachWeighted}) {
        SCOPED_TRACE(fmt::format("seed {}, {}, {}", seed, to_string(variant), to_string(averaging)));
        const FictitiousPlayOptions o = options(variant, averaging);
        const StorageLearning ra = fictitious_play(a, o), rb = fictitious_play(b, o);
        expect_same_profile(a, b, forward, backward, ra, rb);
        ASSERT_EQ(ra.nashconv.size(), rb.nashconv.size());
        for (std::size_t k = 0; k < ra.nashconv.size(); ++k)
          EXPECT_EQ(ra.nashconv[k].sum_over_users, rb.nashconv[k].sum_over_users) << "checkpoint " << k;
        const ProfileEvaluation ea = evaluate_profile(a, ra.policy), eb = evaluate_profile(b, rb.policy);
        ASSERT_TRUE(ea.leader_payoff && eb.leader_payoff);
        EXPECT_EQ(*ea.leader_payoff, *eb.leader_payoff);
      }
  }
}

// Any order of five classes: the sampled variant learns the same bytes of the profile and the
// beliefs; NashConv and U then differ only by the order of their final sums over classes.
TEST(ClassOrder, SampledFictitiousPlayOnClassesInAnyOrderLearnsTheSameProfile) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario base = tiny_scenario(seed, lossy_spec(5));
    const std::vector<std::int64_t> members{2, 1, 4, 3, 6};
    std::vector<std::size_t> forward(5), shuffled(5);
    std::iota(forward.begin(), forward.end(), 0);
    shuffled = forward;
    Rng rng(seed);
    for (std::size_t k = shuffled.size() - 1; k > 0; --k)
      std::swap(shuffled[k], shuffled[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(k)))]);
    if (shuffled == forward) std::swap(shuffled[0], shuffled[4]);
    const StorageGame a(with_classes(base, members, forward)), b(with_classes(base, members, shuffled));
    ASSERT_EQ(a.classes(), 5u);
    for (FictitiousPlayAveraging averaging :
         {FictitiousPlayAveraging::PerState, FictitiousPlayAveraging::ReachWeighted}) {
      SCOPED_TRACE(fmt::format("seed {}, {}", seed, to_string(averaging)));
      const FictitiousPlayOptions o = options(FictitiousPlayVariant::Sampled, averaging);
      const StorageLearning ra = fictitious_play(a, o), rb = fictitious_play(b, o);
      expect_same_profile(a, b, forward, shuffled, ra, rb);
      const double na = ra.nashconv.back().sum_over_users, nb = rb.nashconv.back().sum_over_users;
      EXPECT_NEAR(na, nb, 1e-12 * std::max(1.0, std::abs(na)));
      const double ua = *evaluate_profile(a, ra.policy).leader_payoff,
                   ub = *evaluate_profile(b, rb.policy).leader_payoff;
      EXPECT_NEAR(ua, ub, 1e-12 * std::max(1.0, std::abs(ua)));
    }
  }
}

// The stream keys are identities: distinct for the classes of one game (here every user is a
// class, some with equal parameters, told apart by their rank), the same whatever the order.
TEST(ClassOrder, StreamKeysAreDistinctAndIndependentOfTheOrder) {
  const Scenario base = tiny_scenario(3, lossy_spec(4));
  const StorageGame a(reordered(base, {0, 1, 2, 3, 1, 2}), UserClasses::PerUser);
  std::vector<std::uint64_t> keys;
  for (std::size_t i = 0; i < a.classes(); ++i) keys.push_back(a.stream_key(i));
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end());
  const StorageGame b(reordered(base, {3, 2, 1, 0}));
  const StorageGame c(reordered(base, {0, 1, 2, 3}));
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(b.stream_key(i), c.stream_key(3 - i));
}

}  // namespace
}  // namespace smg
