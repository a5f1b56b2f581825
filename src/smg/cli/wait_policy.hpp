#pragma once
// OpenMP's wait policy for the smg command. libgomp's default lets a thread that has
// finished its share of a parallel loop spin for a while before it sleeps; on a machine
// shared with other work that spinning takes the cores the other threads need (issue 13
// measured 2 threads 3.6× slower at 10^5 users; bench/README.md "Wait policy"). libgomp
// reads OMP_WAIT_POLICY and GOMP_SPINCOUNT once, when it is loaded, before main: to choose
// passive waiting smg sets the variable and executes itself again.

namespace smg::cli {

/// When neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set: sets OMP_WAIT_POLICY=passive and
/// replaces the process by a new run of the same executable (/proc/self/exe) with the same
/// arguments; the process id, and so exit codes and signals, stay the same. Once only: the
/// marker SMG_WAIT_POLICY_CHOSEN in the environment prevents a second time, and is removed
/// again in the new run. When the executable cannot be run again (no /proc), returns and
/// the run goes on with libgomp's default. Call first in main, before anything is written.
void choose_wait_policy(char** argv);

}  // namespace smg::cli
