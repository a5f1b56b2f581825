#pragma once
// The files of `--out DIR` (docs/output-format.md); the directory is written whole
// (io/atomic_file's OutputDirectory: it replaces an earlier DIR, or stays as it was):
//   solve: summary.json, stages.csv, demands.csv (n ≤ kDemandsCsvLimit), demands.npy,
//          fip_trace.csv (FIP only)
//   (price: io/price_files)

#include <cstddef>
#include <filesystem>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// Above this many users demands.csv is left out; demands.npy always carries the profile.
constexpr std::size_t kDemandsCsvLimit = 100'000;

void write_solution_files(const std::filesystem::path& dir, const Scenario& scenario,
                          const DemandGameSolution& solution);

}  // namespace smg
