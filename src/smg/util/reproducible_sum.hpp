#pragma once
// Sums of doubles whose bits depend neither on the order of the terms nor on how the terms are
// split among the processes of a run (docs/parallel.md, "The exchange"): an allreduce of
// integers, which is exact in any order, instead of a gather of every term.
//
// Per entry e, let E_e be the binary exponent of the largest |term| on any process (so every
// |term| < 2^E_e; an exact maximum over the processes). Each term x is cut to the fixed-point
// grid of step u_e = 2^(E_e − kReproducibleSumBits): q = trunc(x / u_e), an integer with
// |q| < 2^kReproducibleSumBits, kept as three 32-bit limbs in int64s. The limbs of every term of
// every process are added as integers (ProcessGroup::sum: MPI_Allreduce with MPI_SUM), which
// cannot overflow for fewer than 2^31 terms, and the exact integer total Q is rounded once:
// the sum is round(Q)·u_e. Its error against the exact sum of the terms is below
// (terms + 1)·u_e, i.e. (terms + 1)·2^−96 times the largest term: far below the double rounding
// of any order of additions (2^−53 per addition). Within a process, threads add chunks of
// rows (util/parallel_for.hpp), also as integers: the same bits for any number of threads.

#include <cstddef>
#include <span>

#include "smg/util/process_group.hpp"

namespace smg {

/// The bits of a term's fixed-point grid below its entry's largest term.
inline constexpr int kReproducibleSumBits = 96;

/// Collective (every process of `group` calls it with the same `entries`): totals[e] = the sum
/// over every process's parts of part[j·entries + e], j the rows of the part. `parts` are this
/// process's terms, each a row-major block of rows × entries numbers (any number of parts, any
/// rows). Throws smg::InternalError on a non-finite term, a part whose size is not a multiple
/// of `entries`, or 2^31 rows or more over the processes.
void reproducible_sums(const ProcessGroup& group, std::span<const std::span<const double>> parts,
                       std::span<double> totals);

}  // namespace smg
