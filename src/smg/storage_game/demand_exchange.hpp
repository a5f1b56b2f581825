#pragma once
// The per-iteration exchange of a storage-game solver over classes (docs/model.md 4.6): every
// class contributes, per entry (a stage game (t, e) of the expected variant, or a stage t of the
// sampled episode), the demand of its members summed; every class's belief then needs the
// total over all classes. Classes may be computed anywhere (threads today; processes that each
// hold some classes with a distributed backend, e.g. MPI, which implements this interface):
// the totals are summed in class order 0, 1, …, n − 1 whatever the partition, so a run has the
// same bytes for any partition of its classes.

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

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
  virtual ~DemandExchange() = default;
  /// totals[e] = Σ_c contribution of class c to entry e over all `classes` classes, added in
  /// class order from 0. `local`: the blocks this process computed, in any order; a
  /// distributed backend gathers the others'. Throws smg::InternalError when the blocks of all
  /// processes do not tile 0..classes − 1 or a block's size is not count × totals.size().
  virtual void total_demand(std::size_t classes, std::span<const ClassBlock> local, std::span<double> totals) = 0;
};

/// The exchange of a process that holds every class (serial and OpenMP runs).
class LocalDemandExchange final : public DemandExchange {
 public:
  void total_demand(std::size_t classes, std::span<const ClassBlock> local, std::span<double> totals) override;
};

/// The exchange of a process group whose processes hold the classes of `shards` (one part
/// each): every process's contributions to every process (ProcessGroup::all_gather), then
/// the sum in class order as LocalDemandExchange's, so that the totals have the same bits
/// for any number of processes. `local` must be this process's part, whole.
class ProcessDemandExchange final : public DemandExchange {
 public:
  ProcessDemandExchange(const ProcessGroup& group, ClassShards shards);
  void total_demand(std::size_t classes, std::span<const ClassBlock> local, std::span<double> totals) override;

 private:
  const ProcessGroup& group_;
  ClassShards shards_;
  std::vector<double> all_;  // every class's contributions
};

/// The exchange of the running process group over `shards` (process_shards): Local for one
/// process, else ProcessDemandExchange.
std::unique_ptr<DemandExchange> make_demand_exchange(const ClassShards& shards);

}  // namespace smg
