#pragma once
// The one place that runs loops in parallel (Ceres' internal/ceres/parallel_for.h is the
// model): every parallel loop of smg goes through parallel_for / parallel_reduce, so that the
// backend (OpenMP today) is this file, and no other file of src/ or python/ has an OpenMP
// pragma (parallel_for_test.cpp checks the tree).
//
// No exception leaves a parallel region (it would end the process): each body runs inside
// ParallelErrors::run (util/parallel.hpp), which keeps the first exception and skips the
// remaining iterations; it is rethrown after the region, in the caller's thread. A per-thread
// Scratch is default-constructed at the top of a thread's part, so its constructor must not
// throw (empty containers; allocate inside the body).

#include <omp.h>

#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "smg/util/parallel.hpp"

namespace smg {

/// How the iterations are dealt to the threads: in equal contiguous parts (Static, for
/// uniform work), or one at a time as threads become free (Dynamic, for uneven work).
enum class Schedule { Static, Dynamic };

/// An empty per-thread scratch for loops that need none.
struct NoScratch {};

/// Runs body(scratch, i) for every i in [begin, end), in parallel when `parallel` (else in
/// order in the calling thread), each thread with its own default-constructed Scratch.
/// Rethrows the first exception of a body after the loop.
template <class Scratch, class Body>
void parallel_for_with(std::int64_t begin, std::int64_t end, bool parallel, Schedule schedule, Body&& body) {
  static_assert(std::is_nothrow_default_constructible_v<Scratch>, "a per-thread scratch must not throw");
  if (begin >= end) return;
  ParallelErrors errors;
  if (schedule == Schedule::Static) {
#pragma omp parallel if (parallel)
    {
      Scratch scratch;
#pragma omp for schedule(static)
      for (std::int64_t i = begin; i < end; ++i) errors.run([&] { body(scratch, i); });
    }
  } else {
#pragma omp parallel if (parallel)
    {
      Scratch scratch;
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t i = begin; i < end; ++i) errors.run([&] { body(scratch, i); });
    }
  }
  errors.rethrow();
}

/// Runs body(i) for every i in [begin, end), in parallel when `parallel`; see parallel_for_with.
template <class Body>
void parallel_for(std::int64_t begin, std::int64_t end, bool parallel, Schedule schedule, Body&& body) {
  parallel_for_with<NoScratch>(begin, end, parallel, schedule, [&](NoScratch&, std::int64_t i) { body(i); });
}
template <class Body>
void parallel_for(std::int64_t begin, std::int64_t end, bool parallel, Body&& body) {
  parallel_for(begin, end, parallel, Schedule::Static, std::forward<Body>(body));
}

/// combine(…combine(combine(identity, term(begin)), term(begin + 1))…, term(end − 1)) in parallel
/// when `parallel`: each thread folds one contiguous part of [begin, end) in order, and the
/// parts are combined in order, so the result depends on the number of threads only through
/// the association of `combine` (none for integer sums and max).
template <class T, class Term, class Combine>
T parallel_reduce(std::int64_t begin, std::int64_t end, bool parallel, T identity, Term&& term, Combine&& combine) {
  if (begin >= end) return identity;
  const int threads = parallel ? omp_get_max_threads() : 1;
  std::vector<T> parts(static_cast<std::size_t>(threads), identity);
  ParallelErrors errors;
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const std::int64_t count = end - begin, team = omp_get_num_threads(), id = omp_get_thread_num();
    const std::int64_t lo = begin + count * id / team, hi = begin + count * (id + 1) / team;
    errors.run([&] {
      T part = identity;
      for (std::int64_t i = lo; i < hi; ++i) part = combine(part, term(i));
      parts[static_cast<std::size_t>(id)] = part;
    });
  }
  errors.rethrow();
  T out = identity;
  for (const T& part : parts) out = combine(out, part);
  return out;
}

/// The number of threads a parallel loop may use.
inline int parallel_threads() { return omp_get_max_threads(); }
/// Sets the threads later parallel loops use (tests).
inline void set_parallel_threads(int threads) { omp_set_num_threads(threads); }

}  // namespace smg
