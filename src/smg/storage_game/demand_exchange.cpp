#include "smg/storage_game/demand_exchange.hpp"

#include <algorithm>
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

std::unique_ptr<DemandExchange> make_demand_exchange() { return std::make_unique<LocalDemandExchange>(); }

}  // namespace smg
