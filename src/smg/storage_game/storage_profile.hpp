#pragma once
// What a policy does with the batteries (issue 10): per class of identical users and stage
// game (t, e), a member's expected state of charge at the start of the stage, the expected
// energy charged and delivered, lost (conversion and standing losses), curtailed own
// generation, the storage costs paid, and the lost energy valued at the stage's expected
// price. Exact: a member's own process (e^t, b^t) is a Markov chain whatever the others do,
// so its distribution is propagated forward (storage_distribution).

#include <cstddef>
#include <vector>

#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/policy_blocks.hpp"

namespace smg {

/// One (class, t, level) with the expectations of one member conditional on e^t = e_l.
struct StorageProfileRow {
  std::size_t class_index = 0;
  int t = 0, level = 0;
  double probability = 0;   ///< Pr(e^t = e_l); the expectations below are 0 where it is 0
  double soc = 0;           ///< E[b^t], stored energy at the start of the stage
  double charge = 0;        ///< E[x], energy taken in at the terminal
  double discharge = 0;     ///< E[y], energy delivered
  double lost = 0;          ///< E[(1 − η_c)·x + (1/η_d − 1)·y + λ·b]
  double curtailed = 0;     ///< E[s], own generation neither consumed nor stored
  double generation = 0;    ///< own generation g(t, e)
  double storage_cost = 0;  ///< E[τ·(x + y) + h·b]
  double price = 0;         ///< E[P | e^t = e_l], from the evaluation
  double loss_value = 0;    ///< lost · price: what the lost energy would cost to buy
};

/// Rows for every class with storage (bmax > 0) or own generation, ordered by class, t,
/// level. `evaluation` gives the expected price per stage game (its `stages`).
std::vector<StorageProfileRow> storage_profile(const StorageGame& game, const Policy& policy,
                                               const ProfileEvaluation& evaluation);

/// The rows of the classes of `block` (a block of a whole policy, policy_blocks.hpp), appended to
/// `rows`: storage_profile is this over one block of every class.
void add_storage_profile(const StorageGame& game, const PolicyBlock& block, const ProfileEvaluation& evaluation,
                         std::vector<StorageProfileRow>& rows);

/// Whether any class has storage or own generation (so that storage_profile has rows).
bool has_storage_profile(const StorageGame& game);

}  // namespace smg
