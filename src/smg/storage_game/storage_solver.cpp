#include "smg/storage_game/storage_solver.hpp"

#include "smg/util/error.hpp"

namespace smg {

std::unique_ptr<StorageSolver> make_storage_solver(const StorageSolverOptions& options) {
  switch (options.algorithm) {
    case StorageAlgorithm::FictitiousPlay:
      return std::make_unique<FictitiousPlaySolver>(options.fictitious_play);
    case StorageAlgorithm::MirrorDescent:
      return std::make_unique<MirrorDescentSolver>(options.mirror_descent);
    case StorageAlgorithm::NoRegret:
      return std::make_unique<NoRegretSolver>(options.no_regret);
  }
  SMG_CHECK(false, "storage algorithm {} has no solver", static_cast<int>(options.algorithm));
  return nullptr;
}

}  // namespace smg
