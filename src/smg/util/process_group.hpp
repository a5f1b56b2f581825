#pragma once
// The processes of one run (docs/parallel.md): a run of smg is one process, or R processes
// started by `mpirun -np R smg ...` (built with -DSMG_MPI=ON), which run the same job on the
// same inputs and share only what their parts of the work computed. The library asks
// processes() and never MPI itself: the MPI backend (util/mpi_process_group.cpp, linked into
// the smg program only) installs itself from main with use_processes(); everything else (the
// Python module, the tests, a build without MPI) sees a group of one.
//
// A collective call must be made by every process of the group, in the same order: a process
// that fails between collectives ends them all (abort), so that none waits for ever.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

namespace smg {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const = 0;  ///< 0 … size() − 1
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }  ///< the process that writes the outputs
  /// Collective: every process's part to every process, in rank order. counts[r] is the
  /// length of rank r's part (the same list on every process); `mine` has counts[rank()]
  /// numbers; `all` has Σ counts and receives rank 0's part, then rank 1's, … Throws
  /// smg::InternalError on sizes that do not match.
  virtual void all_gather(std::span<const double> mine, std::span<const std::size_t> counts,
                          std::span<double> all) const = 0;
  /// Ends every process of the group with exit status `code`; this process's message must be
  /// printed before.
  [[noreturn]] virtual void abort(int code) const = 0;

  // Added for the demand game G2 across processes (demand_game/potential_maximiser.hpp).
  /// Collective: every process's `values` replaced by their sums over the processes. Integer
  /// sums are exact and do not depend on the order of addition: the same for every R.
  virtual void sum(std::span<std::int64_t> values) const = 0;
  /// Collective: every process's `values` replaced by their maxima over the processes (exact).
  virtual void max(std::span<std::int64_t> values) const = 0;
  /// Collective: every process's bytes to rank 0, in rank order. counts[r] is the length of
  /// rank r's part (the same list on every process); on rank 0 `all` has Σ counts bytes and
  /// receives rank 0's part, then rank 1's, …; elsewhere `all` is not read (may be empty).
  virtual void gather_to_root(std::span<const std::byte> mine, std::span<const std::size_t> counts,
                              std::span<std::byte> all) const = 0;
};

/// Process `rank`'s contiguous part of `items` items dealt to `size` processes: its first item
/// and count (the first items % size processes get one more).
struct ProcessPart {
  std::int64_t first = 0, count = 0;
};
inline ProcessPart process_part(std::int64_t items, int rank, int size) {
  const std::int64_t each = items / size, extra = items % size;
  return {rank * each + std::min<std::int64_t>(rank, extra), each + (rank < extra ? 1 : 0)};
}

/// Collective: `step` runs on every process in rank order on the same `data`, rank 0 first, each
/// continuing from what the process before left (rank r's step sees ranks 0 … r − 1's), and
/// every process ends with the data after the last step. A floating-point sum over items dealt
/// out in rank order (a storage game's classes, class_shards.hpp) thus adds in the order of one
/// process's loop and keeps its bits. Sends `data` size − 1 times (one all_gather per process).
void in_rank_order(const ProcessGroup& group, std::span<double> data,
                   const std::function<void(std::span<double>)>& step);

/// The group of this process: the one installed by use_processes, else a group of one.
const ProcessGroup& processes();

/// A group of one (this process alone), whatever processes() is: for work that every process
/// does in full.
const ProcessGroup& one_process();

/// Installs the group of a distributed run (main, after MPI_Init); nullptr returns to one process.
void use_processes(std::unique_ptr<ProcessGroup> group);

/// While one lives, processes() on the thread that made it is `group` (before any ProcessesApart
/// or installed group): for tests that run the processes of a group as threads
/// (tests/threaded_processes.hpp) through code that asks processes().
class ProcessesOnThisThread {
 public:
  explicit ProcessesOnThisThread(const ProcessGroup& group);
  ~ProcessesOnThisThread();
  ProcessesOnThisThread(const ProcessesOnThisThread&) = delete;
  ProcessesOnThisThread& operator=(const ProcessesOnThisThread&) = delete;

 private:
  const ProcessGroup* was_;
};

/// While one lives, processes() is this process alone: work the processes have already dealt
/// out among themselves (a pricing grid's rows, leader/storage_pricing.cpp) runs whole in its
/// process, with no collective. Made and ended by the main thread, outside parallel loops.
class ProcessesApart {
 public:
  ProcessesApart();
  ~ProcessesApart();
  ProcessesApart(const ProcessesApart&) = delete;
  ProcessesApart& operator=(const ProcessesApart&) = delete;

 private:
  bool was_apart_;
};

}  // namespace smg
