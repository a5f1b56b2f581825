#include "smg/util/mpi_process_group.hpp"

#include <mpi.h>

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <vector>

#include <fmt/format.h>

#include "smg/util/error.hpp"
#include "smg/util/process_group.hpp"

namespace smg {
namespace {

class MpiProcessGroup final : public ProcessGroup {
 public:
  MpiProcessGroup() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void all_gather(std::span<const double> mine, std::span<const std::size_t> counts,
                  std::span<double> all) const override {
    SMG_CHECK(counts.size() == static_cast<std::size_t>(size_), "all_gather with {} counts in a group of {}",
              counts.size(), size_);
    SMG_CHECK(counts[static_cast<std::size_t>(rank_)] == mine.size(), "rank {} gives {} numbers, its count is {}",
              rank_, mine.size(), counts[static_cast<std::size_t>(rank_)]);
    const std::size_t total = std::accumulate(counts.begin(), counts.end(), std::size_t{0});
    SMG_CHECK(total == all.size(), "all_gather of {} numbers into {}", total, all.size());
    // MPI counts and displacements are int: a larger exchange is refused, not truncated.
    if (total > static_cast<std::size_t>(INT_MAX))
      throw Error(fmt::format("an exchange between processes of {} numbers is more than MPI's limit of {} per call; "
                              "use fewer classes or storage levels per run",
                              total, INT_MAX));
    std::vector<int> sizes(counts.size()), offsets(counts.size());
    for (std::size_t r = 0, at = 0; r < counts.size(); at += counts[r], ++r)
      sizes[r] = static_cast<int>(counts[r]), offsets[r] = static_cast<int>(at);
    const double* in_place = all.data() + offsets[static_cast<std::size_t>(rank_)];
    const double start = MPI_Wtime();
    MPI_Allgatherv(mine.data() == in_place ? MPI_IN_PLACE : mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE,
                   all.data(), sizes.data(), offsets.data(), MPI_DOUBLE, MPI_COMM_WORLD);
    seconds_ += MPI_Wtime() - start;
    ++calls_;
    numbers_ += static_cast<double>(total);
  }

  /// SMG_MPI_STATS=1: one line per process at the end, for the scaling figures (bench/README.md).
  ~MpiProcessGroup() override {
    if (std::getenv("SMG_MPI_STATS") == nullptr) return;
    fmt::print(stderr, "smg: process {} of {}: {} exchanges, {:.1f} MB received, {:.3f} s in collectives (waiting included), {:.3f} s in all\n",
               rank_, size_, calls_, numbers_ * sizeof(double) / 1e6, seconds_, MPI_Wtime() - started_);
  }

  void sum(std::span<std::int64_t> values) const override { all_reduce(values, MPI_SUM); }
  void max(std::span<std::int64_t> values) const override { all_reduce(values, MPI_MAX); }

  void gather_to_root(std::span<const std::byte> mine, std::span<const std::size_t> counts,
                      std::span<std::byte> all) const override {
    SMG_CHECK(counts.size() == static_cast<std::size_t>(size_), "gather_to_root with {} counts in a group of {}",
              counts.size(), size_);
    SMG_CHECK(counts[static_cast<std::size_t>(rank_)] == mine.size(), "rank {} gives {} bytes, its count is {}", rank_,
              mine.size(), counts[static_cast<std::size_t>(rank_)]);
    const std::size_t total = std::accumulate(counts.begin(), counts.end(), std::size_t{0});
    SMG_CHECK(rank_ != 0 || total == all.size(), "gather_to_root of {} bytes into {}", total, all.size());
    if (total > static_cast<std::size_t>(INT_MAX))
      throw InternalError(fmt::format("gather_to_root of {} bytes: callers send at most {} per call", total, INT_MAX));
    std::vector<int> sizes(counts.size()), offsets(counts.size());
    for (std::size_t r = 0, at = 0; r < counts.size(); at += counts[r], ++r)
      sizes[r] = static_cast<int>(counts[r]), offsets[r] = static_cast<int>(at);
    const double start = MPI_Wtime();
    MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, rank_ == 0 ? all.data() : nullptr, sizes.data(),
                offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
    seconds_ += MPI_Wtime() - start;
    ++calls_;
    numbers_ += static_cast<double>(total) / sizeof(double);
  }

  /// Integers combined by `op` over the processes, in place (exact in any order).
  void all_reduce(std::span<std::int64_t> values, MPI_Op op) const {
    SMG_CHECK(values.size() <= static_cast<std::size_t>(INT_MAX), "an allreduce of {} numbers", values.size());
    const double start = MPI_Wtime();
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, op, MPI_COMM_WORLD);
    seconds_ += MPI_Wtime() - start;
    ++calls_;
    numbers_ += static_cast<double>(values.size());
  }

  [[noreturn]] void abort(int code) const override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::abort();  // MPI_Abort does not return
  }

 private:
  int rank_ = 0, size_ = 1;
  const double started_ = MPI_Wtime();
  mutable double seconds_ = 0, numbers_ = 0;
  mutable std::int64_t calls_ = 0;
};

}  // namespace

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
  if (!launched_by_mpi()) return;
  started_ = true;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  use_processes(std::make_unique<MpiProcessGroup>());
}

MpiSession::~MpiSession() {
  if (!started_) return;
  use_processes(nullptr);  // prints its statistics, before MPI ends
  MPI_Finalize();
}

}  // namespace smg
