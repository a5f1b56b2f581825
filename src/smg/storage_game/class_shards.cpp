#include "smg/storage_game/class_shards.hpp"

#include <algorithm>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {

ClassShards shard_classes(const StorageGame& game, int parts) {
  SMG_CHECK(parts >= 1, "{} parts", parts);
  const std::size_t n = game.classes();
  const auto total = static_cast<long double>(game.probabilities());
  ClassShards shards;
  shards.bounds.assign(static_cast<std::size_t>(parts) + 1, n);
  shards.bounds[0] = 0;
  // Part r ends at the first class whose start reaches r/parts of the probabilities.
  std::size_t i = 0;
  for (int r = 1; r < parts; ++r) {
    const long double target = total * r / parts;
    while (i < n && static_cast<long double>(game.probability_index(i, 0, 0, 0)) < target) ++i;
    shards.bounds[static_cast<std::size_t>(r)] = i;
  }
  return shards;
}

ClassShards process_shards(const StorageGame& game) { return shard_classes(game, processes().size()); }

void share_classes(const ProcessGroup& group, const ClassShards& shards,
                   const std::function<std::size_t(std::size_t)>& start, std::span<double> data) {
  SMG_CHECK_EQ(shards.parts(), group.size());
  if (group.size() == 1) return;
  std::vector<std::size_t> counts(static_cast<std::size_t>(group.size()));
  for (int r = 0; r < group.size(); ++r)
    counts[static_cast<std::size_t>(r)] = start(shards.last(r)) - start(shards.first(r));
  const std::size_t from = start(shards.first(group.rank()));
  group.all_gather(data.subspan(from, counts[static_cast<std::size_t>(group.rank())]), counts, data);
}

void share_entries(const ProcessGroup& group, const ClassShards& shards, std::span<const ClassEntries> entries,
                   std::span<double> data) {
  SMG_CHECK_EQ(shards.parts(), group.size());
  if (group.size() == 1) return;
  std::size_t total = 0;
  for (const ClassEntries& e : entries) total += e.count;
  // Every process gives a slice of `total` numbers: its classes' entries, 0 for the others'.
  const auto R = static_cast<std::size_t>(group.size()), rank = static_cast<std::size_t>(group.rank());
  std::vector<double> slices(R * total, 0.0);
  const auto owner = [&](std::size_t i) {
    const auto r = std::upper_bound(shards.bounds.begin(), shards.bounds.end(), i) - shards.bounds.begin() - 1;
    return static_cast<std::size_t>(r);
  };
  std::size_t at = 0;
  for (const ClassEntries& e : entries) {
    if (owner(e.class_index) == rank)
      std::copy_n(data.begin() + static_cast<std::ptrdiff_t>(e.at), e.count,
                  slices.begin() + static_cast<std::ptrdiff_t>(rank * total + at));
    at += e.count;
  }
  const std::vector<std::size_t> counts(R, total);
  group.all_gather(std::span<const double>(slices.data() + rank * total, total), counts, slices);
  at = 0;
  for (const ClassEntries& e : entries) {
    std::copy_n(slices.begin() + static_cast<std::ptrdiff_t>(owner(e.class_index) * total + at), e.count,
                data.begin() + static_cast<std::ptrdiff_t>(e.at));
    at += e.count;
  }
}

void share_policy(const ProcessGroup& group, const ClassShards& shards, const StorageGame& game, Policy& policy) {
  const std::size_t n = game.classes();
  share_classes(
      group, shards,
      [&](std::size_t i) { return i < n ? game.probability_index(i, 0, 0, 0) : game.probabilities(); },
      policy.probability);
}

void share_blocks(const ProcessGroup& group, const ClassShards& shards, std::size_t per_class,
                  std::span<double> data) {
  share_classes(
      group, shards, [per_class](std::size_t i) { return i * per_class; }, data);
}

Policy window_start_policy(const StorageGame& window, const StorageGame& whole, const Policy& initial) {
  if (initial.probability.empty()) return Policy::uniform(window);
  const std::size_t offset = window.class_offset();
  const std::size_t from = offset < whole.classes() ? whole.probability_index(offset, 0, 0, 0) : whole.probabilities();
  Policy policy;
  policy.probability.assign(initial.probability.begin() + static_cast<std::ptrdiff_t>(from),
                            initial.probability.begin() + static_cast<std::ptrdiff_t>(from + window.probabilities()));
  return policy;
}

}  // namespace smg
