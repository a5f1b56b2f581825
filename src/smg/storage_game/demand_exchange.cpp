#include "smg/storage_game/demand_exchange.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {

void LocalDemandExchange::total_demand(std::size_t classes, std::span<const ClassBlock> local,
                                       std::span<double> totals) {
  const std::size_t entries = totals.size();
  std::vector<const ClassBlock*> order;
  order.reserve(local.size());
  for (const ClassBlock& block : local)
    if (block.count > 0) order.push_back(&block);
  std::sort(order.begin(), order.end(), [](const ClassBlock* a, const ClassBlock* b) { return a->first < b->first; });
  std::fill(totals.begin(), totals.end(), 0.0);
  std::size_t next = 0;  // the class to add next
  for (const ClassBlock* block : order) {
    SMG_CHECK(block->first == next, "the blocks of classes do not tile 0..{}: class {} follows class {}", classes,
              block->first + 1, next);
    SMG_CHECK_EQ(block->contributions.size(), block->count * entries);
    for (std::size_t j = 0; j < block->count; ++j) {
      const double* x = block->contributions.data() + j * entries;
      for (std::size_t e = 0; e < entries; ++e) totals[e] += x[e];
    }
    next += block->count;
  }
  SMG_CHECK(next == classes, "the blocks of classes cover {} of {} classes", next, classes);
}

ProcessDemandExchange::ProcessDemandExchange(const ProcessGroup& group, ClassShards shards)
    : group_(group), shards_(std::move(shards)) {
  SMG_CHECK_EQ(shards_.parts(), group_.size());
}

void ProcessDemandExchange::total_demand(std::size_t classes, std::span<const ClassBlock> local,
                                         std::span<double> totals) {
  const std::size_t entries = totals.size();
  SMG_CHECK_EQ(shards_.bounds.back(), classes);
  all_.resize(classes * entries);
  const std::size_t first = shards_.first(group_.rank()), last = shards_.last(group_.rank());
  std::size_t covered = 0;
  for (const ClassBlock& block : local) {
    if (block.count == 0) continue;
    SMG_CHECK(block.first >= first && block.first + block.count <= last,
              "rank {} gives classes {}..{}, it holds {}..{}", group_.rank(), block.first, block.first + block.count,
              first, last);
    SMG_CHECK_EQ(block.contributions.size(), block.count * entries);
    std::copy(block.contributions.begin(), block.contributions.end(),
              all_.begin() + static_cast<std::ptrdiff_t>(block.first * entries));
    covered += block.count;
  }
  SMG_CHECK(covered == last - first, "rank {} gives {} of its {} classes", group_.rank(), covered, last - first);
  share_blocks(group_, shards_, entries, all_);
  const ClassBlock everything{0, classes, all_};
  LocalDemandExchange().total_demand(classes, std::span(&everything, 1), totals);
}

std::unique_ptr<DemandExchange> make_demand_exchange(const ClassShards& shards) {
  if (processes().size() == 1) return std::make_unique<LocalDemandExchange>();
  return std::make_unique<ProcessDemandExchange>(processes(), shards);
}

}  // namespace smg
