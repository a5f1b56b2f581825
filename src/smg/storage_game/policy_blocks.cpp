#include "smg/storage_game/policy_blocks.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {

PolicyBlocks::PolicyBlocks(const StorageGame& game, const Policy& whole) : game_(game), part_(whole) {
  SMG_CHECK(whole.probability.size() == game.probabilities(), "a policy of {} numbers for {}",
            whole.probability.size(), game.probabilities());
}

PolicyBlocks::PolicyBlocks(const ProcessGroup& group, ClassShards shards, const StorageGame& game, const Policy& part,
                           std::size_t round)
    : game_(game), part_(part), group_(&group), shards_(std::move(shards)), round_(round) {
  SMG_CHECK_EQ(shards_.parts(), group.size());
  SMG_CHECK(round_ > 0, "rounds of 0 numbers");
  const std::size_t mine = game.probabilities_of(shards_.first(group.rank()), shards_.last(group.rank()));
  SMG_CHECK(part.probability.size() >= mine, "process {} holds {} numbers of its {}", group.rank(),
            part.probability.size(), mine);
}

void PolicyBlocks::each(const std::function<void(const PolicyBlock&)>& read) const {
  if (group_ == nullptr || group_->size() == 1) {
    if (game_.classes() > 0) read({0, game_.classes(), &part_});
    return;
  }
  const ProcessGroup& group = *group_;
  const int R = group.size(), rank = group.rank();
  if (rank == 0 && shards_.last(0) > 0) read({0, shards_.last(0), &part_});
  std::vector<std::size_t> counts(static_cast<std::size_t>(R), 0);
  for (int r = 1; r < R; ++r) {
    const std::size_t own = shards_.first(r);  // process r's first class: its policy's entry 0
    for (std::size_t a = shards_.first(r); a < shards_.last(r);) {
      // The block [a, b): whole classes of at most round_ numbers, at least one class.
      std::size_t b = a + 1;
      while (b < shards_.last(r) && game_.probabilities_of(a, b + 1) <= round_) ++b;
      const std::size_t numbers = game_.probabilities_of(a, b);
      std::fill(counts.begin(), counts.end(), 0);
      counts[static_cast<std::size_t>(r)] = numbers * sizeof(double);
      std::span<const std::byte> mine;
      if (rank == r)
        mine = std::as_bytes(
            std::span<const double>(part_.probability.data() + game_.probabilities_of(own, a), numbers));
      if (rank == 0) {
        received_.probability.resize(numbers);
        largest_ = std::max(largest_, numbers);
      }
      group.gather_to_root(mine, counts,
                           rank == 0 ? std::as_writable_bytes(std::span<double>(received_.probability))
                                     : std::span<std::byte>());
      if (rank == 0 && read) read({a, b, &received_});
      a = b;
    }
  }
  if (rank == 0) received_ = Policy();
}

PolicyBlocks policy_blocks(const StorageGame& game, const StorageLearning& learning) {
  if (!learning.sharded) return PolicyBlocks(game, learning.policy);
  return PolicyBlocks(processes(), process_shards(game), game, learning.policy);
}

}  // namespace smg
