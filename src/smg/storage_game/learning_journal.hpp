#pragma once
// A learning run's journal as its solver sees it (StorageJournal, storage_learning.hpp): after
// a checkpoint that is not the last, the run's state is packed (util/packet.hpp: numbers as
// their bytes, so a resumed run reads back the bits it saved) and handed to the journal's
// `save` when the throttle allows (util/save_throttle.hpp); a run given a saved state reads it
// back and continues after that checkpoint. Every solver's state starts with the same head:
//   its layout's tag (the solver and the layout's version), the run's shape (the algorithm,
//   K, the game's classes, stage games and action probabilities), iteration k, the index of
//   the next checkpoint, the learning so far (StorageLearning: the policy, the beliefs, the
//   checkpoints' NashConv or CCE gap, the traces, the flags, the seconds learned so far);
// the solver's own state follows (fictitious play: the renewable path's random stream and the
// reach-weighted averaging's reach; OMD: the cumulated Q-values; regret matching: its play,
// regrets, average's sums and empirical play).

#include <cstddef>
#include <cstdint>
#include <functional>

#include "smg/storage_game/storage_game.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/packet.hpp"
#include "smg/util/save_throttle.hpp"

namespace smg {

/// Where a resumed run stands: after iteration `iteration`, `next_checkpoint` the index of its
/// next checkpoint in StorageLearning::checkpoints.
struct LearningJournalPosition {
  std::int64_t iteration = 0;
  std::size_t next_checkpoint = 0;
};

class LearningJournal {
 public:
  /// The journal of a run of `algorithm` for `iterations` on `game`, its state's layout tagged
  /// `format`; `journal` null: none (nothing saved, nothing resumed).
  LearningJournal(const StorageJournal* journal, std::uint64_t format, const StorageGame& game,
                  StorageAlgorithm algorithm, std::int64_t iterations);

  /// Bytes the journal holds beyond the run's own state, for the run's memory estimate: the
  /// saved state it resumes from, and one packed state at each save (the policy, the beliefs
  /// and `solver_doubles` numbers of the solver's own state).
  long double memory(long double solver_doubles) const;
  /// Whether the run resumes from a saved state.
  bool resuming() const;
  /// The saved state: its head into `learning` (replacing it), the solver's own state read by
  /// `body`. Throws Error("resume") when the state is of another solver, layout or run shape,
  /// or damaged (cut short, or not read whole), and when this is a run of several processes.
  LearningJournalPosition resume(StorageLearning& learning, const std::function<void(PacketReader&)>& body) const;
  /// After the checkpoint of iteration k (not the run's last; `next_checkpoint` the next one's
  /// index): packs the head and the solver's state (`body`) and saves them, when the journal
  /// has a `save`, the throttle allows and the run is one process.
  void checkpoint(std::int64_t k, std::size_t next_checkpoint, const StorageLearning& learning,
                  const std::function<void(PacketWriter&)>& body);

 private:
  const StorageJournal* journal_;
  std::uint64_t format_;
  StorageAlgorithm algorithm_;
  std::int64_t iterations_;
  std::uint64_t classes_, stage_games_, probabilities_;
  SaveThrottle throttle_;
};

}  // namespace smg
