#pragma once
// The MPI backend of util/process_group.hpp (built with -DSMG_MPI=ON, linked into the smg
// program only): MPI_COMM_WORLD as the run's group. all_gather is MPI_Allgatherv, so what each
// process receives does not depend on how the work was split: the callers add the parts up in
// their own fixed order; sum and max are MPI_Allreduce of int64, exact in any order (the
// reproducible sums of util/reproducible_sum.hpp). A run has the same bytes for every number
// of processes.

namespace smg {

/// Whether this process was started by an MPI launcher (mpirun, mpiexec, srun: their
/// environment variables say so). A program started alone runs as one process without MPI.
bool launched_by_mpi();

/// When launched_by_mpi(): MPI_Init_thread (funneled: only the main thread calls MPI) and the
/// group installed by use_processes while it lives, MPI_Finalize at its end; else nothing.
/// Call after handle_interrupts, so that MPI's threads inherit the blocked signals.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool started_ = false;
};

}  // namespace smg
