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

/// On rank 0 (the process that writes). A solution whose profile is shared across processes
/// (DemandGameSolution::parts, n > kDemandsCsvLimit) is collective: demands.npy and values.npy
/// are streamed from every process's part (demand_game/shared_profile.hpp) while the other
/// processes call share_solution_files; a smaller one must be gathered first (gather_profiles).
void write_solution_files(const std::filesystem::path& dir, const Scenario& scenario,
                          const DemandGameSolution& solution, const Json& metadata);

/// Collective under mpirun, before the outputs: a profile shared across processes comes to
/// rank 0 whole when an output reads it user by user: the JSON per user on stdout
/// (`per_user_json`) or, with `files`, demands.csv and users.csv (n ≤ kDemandsCsvLimit).
/// Otherwise it stays shared, and write_solution_files streams it.
void gather_profiles_for_outputs(DemandGameSolution& solution, bool per_user_json, bool files);

/// The other processes' half of write_solution_files (collective, writes nothing): their parts
/// of a shared profile to rank 0. Nothing for a solution that is not shared.
void share_solution_files(const DemandGameSolution& solution);

}  // namespace smg
