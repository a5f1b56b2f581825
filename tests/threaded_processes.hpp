#pragma once
// A ProcessGroup of R parts in one process, for tests: run_processes(R, job) runs job(group)
// for ranks 0..R−1 on R threads, and each group's collectives meet the others' at a barrier
// as MPI's would (every part's numbers in rank order; integer sums exact). Code written
// against processes() is then tested across "processes" without mpirun.

#include <algorithm>
#include <barrier>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <thread>
#include <vector>

#include "smg/util/error.hpp"
#include "smg/util/process_group.hpp"

namespace smg::testing {

class ThreadedProcesses final : public ProcessGroup {
 public:
  struct Shared {
    explicit Shared(int size) : size(size), sync(size), doubles(size), ints(size), bytes(size) {}
    int size;
    std::barrier<> sync;
    std::vector<std::vector<double>> doubles;
    std::vector<std::vector<std::int64_t>> ints;
    std::vector<std::vector<std::byte>> bytes;
  };
  ThreadedProcesses(Shared& shared, int rank) : shared_(shared), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return shared_.size; }

  void all_gather(std::span<const double> mine, std::span<const std::size_t> counts,
                  std::span<double> all) const override {
    SMG_CHECK(counts[static_cast<std::size_t>(rank_)] == mine.size(), "rank {}: {} numbers", rank_, mine.size());
    shared_.doubles[static_cast<std::size_t>(rank_)].assign(mine.begin(), mine.end());  // mine may alias all
    shared_.sync.arrive_and_wait();
    std::size_t at = 0;
    for (const std::vector<double>& part : shared_.doubles) {
      SMG_CHECK(at + part.size() <= all.size(), "all_gather into {}", all.size());
      std::copy(part.begin(), part.end(), all.begin() + static_cast<std::ptrdiff_t>(at));
      at += part.size();
    }
    SMG_CHECK(at == all.size(), "all_gather of {} into {}", at, all.size());
    shared_.sync.arrive_and_wait();
  }

  void sum(std::span<std::int64_t> values) const override {
    reduce(values, [](std::int64_t a, std::int64_t b) { return a + b; });
  }
  void max(std::span<std::int64_t> values) const override {
    reduce(values, [](std::int64_t a, std::int64_t b) { return std::max(a, b); });
  }

  template <class Op>
  void reduce(std::span<std::int64_t> values, Op op) const {
    shared_.ints[static_cast<std::size_t>(rank_)].assign(values.begin(), values.end());
    shared_.sync.arrive_and_wait();
    for (std::size_t j = 0; j < values.size(); ++j) {
      std::int64_t total = shared_.ints[0].at(j);
      for (const std::vector<std::int64_t>& part : shared_.ints) {
        SMG_CHECK(part.size() == values.size(), "sums of {} and {} numbers", part.size(), values.size());
        if (&part != &shared_.ints[0]) total = op(total, part[j]);
      }
      values[j] = total;
    }
    shared_.sync.arrive_and_wait();
  }

  void gather_to_root(std::span<const std::byte> mine, std::span<const std::size_t> counts,
                      std::span<std::byte> all) const override {
    SMG_CHECK(counts[static_cast<std::size_t>(rank_)] == mine.size(), "rank {}: {} bytes", rank_, mine.size());
    shared_.bytes[static_cast<std::size_t>(rank_)].assign(mine.begin(), mine.end());
    shared_.sync.arrive_and_wait();
    if (rank_ == 0) {
      std::size_t at = 0;
      for (const std::vector<std::byte>& part : shared_.bytes) {
        SMG_CHECK(at + part.size() <= all.size(), "gather_to_root into {}", all.size());
        std::copy(part.begin(), part.end(), all.begin() + static_cast<std::ptrdiff_t>(at));
        at += part.size();
      }
    }
    shared_.sync.arrive_and_wait();
  }

  [[noreturn]] void abort(int code) const override { std::exit(code); }

 private:
  Shared& shared_;
  int rank_;
};

/// Runs job(group, rank) for every rank of a group of `size` on its own thread; returns when all end.
inline void run_processes(int size, const std::function<void(const ProcessGroup&, int)>& job) {
  ThreadedProcesses::Shared shared(size);
  std::vector<std::thread> threads;
  for (int r = 0; r < size; ++r)
    threads.emplace_back([&shared, &job, r] {
      const ThreadedProcesses group(shared, r);
      job(group, r);
    });
  for (std::thread& t : threads) t.join();
}

/// run_processes with processes() on each thread its group (ProcessesOnThisThread): job(rank) runs
/// code that asks processes() as process `rank` of `size`.
inline void run_as_processes(int size, const std::function<void(int)>& job) {
  run_processes(size, [&job](const ProcessGroup& group, int rank) {
    const ProcessesOnThisThread here(group);
    job(rank);
  });
}

}  // namespace smg::testing
