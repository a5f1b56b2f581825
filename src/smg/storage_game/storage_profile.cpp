#include "smg/storage_game/storage_profile.hpp"

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

bool profiled(const StorageGame& game, std::size_t i) {
  return game.storage_levels(i) > 1 || game.physics(i).has_generation();
}

}  // namespace

bool has_storage_profile(const StorageGame& game) {
  for (std::size_t i = 0; i < game.classes(); ++i)
    if (profiled(game, i)) return true;
  return false;
}

std::vector<StorageProfileRow> storage_profile(const StorageGame& game, const Policy& policy,
                                               const ProfileEvaluation& evaluation) {
  std::vector<StorageProfileRow> rows;
  add_storage_profile(game, PolicyBlock{0, game.classes(), &policy}, evaluation, rows);
  return rows;
}

void add_storage_profile(const StorageGame& game, const PolicyBlock& block, const ProfileEvaluation& evaluation,
                         std::vector<StorageProfileRow>& rows) {
  const int T = game.stages(), L = game.levels();
  SMG_CHECK(evaluation.stages.size() == static_cast<std::size_t>(T * L), "evaluation has {} stage games, game {}",
            evaluation.stages.size(), T * L);
  for (std::size_t i = block.first; i < block.last; ++i) {
    if (!profiled(game, i)) continue;
    const int B = game.storage_levels(i);
    const std::vector<double> where = storage_distribution(game, block.at(game, i, 0, 0, 0), i);  // Pr(t, l, b)
    for (int t = 0; t < T; ++t)
      for (int l = 0; l < L; ++l) {
        const std::size_t s = static_cast<std::size_t>(t * L + l);
        StorageProfileRow r;
        r.class_index = i, r.t = t, r.level = l;
        r.generation = game.own_generation(i, t, l);
        r.price = evaluation.stages[s].price;
        for (int b = 0; b < B; ++b) {
          const double w = where[s * static_cast<std::size_t>(B) + static_cast<std::size_t>(b)];
          if (w == 0) continue;
          r.probability += w;
          r.soc += w * b;
          const double* pi = block.at(game, i, t, l, b);
          for (int k = 0; k < game.action_count(i, t, l, b); ++k) {
            if (pi[k] == 0) continue;
            const StorageStep& step = game.action_step(i, t, l, b, k);
            const double p = w * pi[k];
            r.charge += p * step.charge;
            r.discharge += p * step.discharge;
            r.lost += p * step.lost;
            r.curtailed += p * step.curtailed;
            r.storage_cost += p * step.cost;
          }
        }
        if (r.probability > 0)
          for (double* v : {&r.soc, &r.charge, &r.discharge, &r.lost, &r.curtailed, &r.storage_cost})
            *v /= r.probability;
        r.loss_value = r.lost * r.price;
        rows.push_back(r);
      }
  }
}

}  // namespace smg
