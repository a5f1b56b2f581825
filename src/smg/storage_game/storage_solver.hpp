#pragma once
// The storage game's solvers created from options (Ceres' LinearSolver::Create(options) is the
// model): the options name the algorithm and carry each algorithm's own options; the caller
// gets a StorageSolver (storage_learning.hpp) and a StorageLearning back, whichever it is.
// Adding a solver: a value and a name in kStorageAlgorithms, its options struct here, a class
// implementing StorageSolver, and a case in make_storage_solver.

#include <memory>

#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/mirror_descent.hpp"
#include "smg/storage_game/no_regret.hpp"
#include "smg/storage_game/storage_learning.hpp"

namespace smg {

struct StorageSolverOptions {
  StorageAlgorithm algorithm = StorageAlgorithm::FictitiousPlay;  ///< default "fp"
  FictitiousPlayOptions fictitious_play;                          ///< used by "fp"
  MirrorDescentOptions mirror_descent;                            ///< used by "omd"
  NoRegretOptions no_regret;                                      ///< used by "cce"
};

/// The solver `options.algorithm` with its options.
std::unique_ptr<StorageSolver> make_storage_solver(const StorageSolverOptions& options);

}  // namespace smg
