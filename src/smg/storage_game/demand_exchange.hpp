#pragma once
// The per-iteration exchange of a storage-game solver over classes (docs/model.md 4.6): every
// class contributes, per entry (a stage game (t, e) of the expected variant, or a stage t of the
// sampled episode), the demand of its members summed; every class's belief then needs the
// total over all classes. Classes may be computed anywhere (threads; processes that each hold
// some classes, util/process_group.hpp): the totals are reproducible sums
// (util/reproducible_sum.hpp), exact integer sums on a fixed-point grid rounded once, so they
// do not depend on the order of the classes or on their partition, and a run has the same bytes
// for any number of processes. With several processes an exchange sends 4 integers per entry,
// whatever the number of classes.

#include <cstddef>
#include <memory>
#include <span>

#include "smg/storage_game/class_shards.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

/// The contributions of the consecutive classes [first, first + count): count × entries
/// numbers, class-major (class first + j's entry e at j·entries + e).
struct ClassBlock {
  std::size_t first = 0, count = 0;
  std::span<const double> contributions;
};

class DemandExchange {
 public:
  /// The exchange among the processes of `group`, process r holding the classes of part r of
  /// `shards` (one part per process).
  DemandExchange(const ProcessGroup& group, ClassShards shards);
  /// One process holding every one of `classes` classes.
  explicit DemandExchange(std::size_t classes);

  /// Collective: totals[e] = Σ_c contribution of class c to entry e over all `classes` classes
  /// (a reproducible sum). `local`: the blocks this process computed, in any order, tiling its
  /// part. Throws smg::InternalError when they do not, when `classes` is not the shards' count
  /// or a block's size is not count × totals.size().
  void total_demand(std::size_t classes, std::span<const ClassBlock> local, std::span<double> totals);

 private:
  const ProcessGroup& group_;
  ClassShards shards_;
};

/// The exchange of the running process group over `shards` (process_shards).
std::unique_ptr<DemandExchange> make_demand_exchange(const ClassShards& shards);

}  // namespace smg
