#include "smg/storage_game/demand_exchange.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "smg/util/error.hpp"
#include "smg/util/reproducible_sum.hpp"

namespace smg {

DemandExchange::DemandExchange(const ProcessGroup& group, ClassShards shards)
    : group_(group), shards_(std::move(shards)) {
  SMG_CHECK_EQ(shards_.parts(), group_.size());
}

DemandExchange::DemandExchange(std::size_t classes) : DemandExchange(one_process(), ClassShards{{0, classes}}) {}

void DemandExchange::total_demand(std::size_t classes, std::span<const ClassBlock> local, std::span<double> totals) {
  const std::size_t entries = totals.size();
  SMG_CHECK(shards_.bounds.back() == classes, "an exchange over {} classes, the shards hold {}", classes,
            shards_.bounds.back());
  std::vector<const ClassBlock*> order;
  order.reserve(local.size());
  for (const ClassBlock& block : local)
    if (block.count > 0) order.push_back(&block);
  std::sort(order.begin(), order.end(), [](const ClassBlock* a, const ClassBlock* b) { return a->first < b->first; });
  const std::size_t first = shards_.first(group_.rank()), last = shards_.last(group_.rank());
  std::vector<std::span<const double>> parts;
  parts.reserve(order.size());
  std::size_t next = first;  // the class expected next
  for (const ClassBlock* block : order) {
    SMG_CHECK(block->first == next && block->first + block->count <= last,
              "the blocks of process {} do not tile its classes {}..{}: classes {}..{} follow class {}", group_.rank(),
              first, last, block->first, block->first + block->count, next);
    SMG_CHECK_EQ(block->contributions.size(), block->count * entries);
    parts.push_back(block->contributions);
    next += block->count;
  }
  SMG_CHECK(next == last, "the blocks of process {} cover its classes {}..{} up to {}", group_.rank(), first, last,
            next);
  reproducible_sums(group_, parts, totals);
}

std::unique_ptr<DemandExchange> make_demand_exchange(const ClassShards& shards) {
  return std::make_unique<DemandExchange>(processes(), shards);
}

}  // namespace smg
