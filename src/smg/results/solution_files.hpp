#pragma once
// The files of `--out DIR` (docs/output-format.md); the directory is written whole
// (results/atomic_file's OutputDirectory: it replaces an earlier DIR, or stays as it was):
//   solve: summary.json, stages.csv, per user demands.npy, theta.npy, values.npy at any n and,
//          for n ≤ kDemandsCsvLimit, the same in long format: demands.csv (user, t, level,
//          omega, demand) and users.csv (user, theta, value); fip_trace.csv (FIP only)
//   (price: results/price_files)
// `metadata` is the block of results/metadata.hpp.

#include <cstddef>
#include <filesystem>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/results/solution_json.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// Above this many users demands.csv and users.csv are left out; the .npy files always carry
/// the profile, θ and the values.
constexpr std::size_t kDemandsCsvLimit = 100'000;

void write_solution_files(const std::filesystem::path& dir, const Scenario& scenario,
                          const DemandGameSolution& solution, const Json& metadata);

}  // namespace smg
