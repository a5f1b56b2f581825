#pragma once
// Writers and the policy reader of the storage game G1 (docs/storage-game.md), per class of
// identical users (with its count):
//   policy JSON   {"format": "smg-policy", "version": 2, "metadata", "users", "classes", "stages",
//                  "levels", "policy": [{"class", "count", "states": [{"t", "level", "b",
//                  "actions": [{"d", "c", "p"}, …]}, …]}, …]}  (1-based class, t, level; actions
//                 with p > 0); version 1 (per user, "user" instead of "class") is read when every
//                 class has one member
//   learn --out   learn.json (without the policy), nashconv.csv, classes.csv,
//                 action_probabilities.csv, policy.csv, policy.json
// NashConv is reported as the sum over users and the mean per user, named so, with
// reported_nashconv's rounding rule. The --out directory is written whole (results/atomic_file's
// OutputDirectory); `metadata` is the block of results/metadata.hpp.

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "smg/leader/cce_band.hpp"
#include "smg/model/scenario.hpp"
#include "smg/results/solution_json.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/policy_blocks.hpp"
#include "smg/storage_game/storage_profile.hpp"

namespace smg {

/// Every class: its number, count, first member (1-based) and parameters.
Json classes_json(const StorageGame& game);
/// The policy document in memory; write_policy_json streams the same bytes as its dump(1)
/// and a newline without building it (results/json_writer.hpp).
Json policy_json(const StorageGame& game, const Policy& policy, const Json& metadata);
void write_policy_json(std::ostream& out, const StorageGame& game, const Policy& policy, const Json& metadata);
/// The same from a policy's blocks (storage_game/policy_blocks.hpp): collective when they are
/// sharded; only the reading process (rank 0) writes to `out`.
void write_policy_json(std::ostream& out, const StorageGame& game, const PolicyBlocks& blocks, const Json& metadata);
/// Reads a policy for `game`; throws smg::Error naming the file and the JSON path when the
/// file is not a complete, feasible policy of this game (probabilities ≥ 0 summing to 1 ±1e-9).
/// Both read as a stream (inputs/policy_reader.hpp): no size limit but the Policy's memory.
Policy read_policy_file(const std::filesystem::path& file, const StorageGame& game,
                        std::string* scenario_sha256 = nullptr);
/// Only classes [first, last) kept (every class read and checked): the policy of
/// game.window(first, last) (inputs/policy_reader.hpp).
Policy read_policy_file(const std::filesystem::path& file, const StorageGame& game, std::size_t first,
                        std::size_t last, std::string* scenario_sha256 = nullptr);
Policy parse_policy(const std::string& text, const std::string& source, const StorageGame& game);

/// One stage game's E[D] and E[P]: t and level (1-based), omega (the level's value), e, Pr(e).
Json stage_expectation_json(const RenewableChain& chain, const StageExpectation& s);
/// Stages with t and level (1-based) and omega, the level's value.
Json evaluation_json(const StorageGame& game, const ProfileEvaluation& e);
/// "tree (exact), 39 nodes", or the Monte Carlo paths and how their number was chosen.
std::string evaluation_method_text(const ProfileEvaluation& e);
Json nashconv_json(const NashConvResult& r);
/// The NashConv bound by information relaxation ("nashconv_bound" of evaluate and learn JSON,
/// docs/output-format.md): kind, method, exact, paths, seed (sampled), penalty, the mean per user
/// and sum over users, the standard error, the confidence bound mean + 2·SE and its level, and per class
/// the gains' bounds, their standard errors and the relaxed values.
Json nashconv_bound_json(const RelaxationBound& b);
/// The bound's lines of the tables: "NashConv bound by information relaxation ≤ …" and per class.
std::string nashconv_bound_text(const StorageGame& game, const RelaxationBound& b);

/// learn.json's "cce_band" (docs/output-format.md): the band's ends, its stage games, the limit, and
/// the aggregator's view under the learned CCE (`learned`: U, revenue, peak, whether U is in the band).
Json cce_band_json(const StorageGame& game, const GameCceBand& band, const ProfileEvaluation& learned);
/// The learn table's line of the band.
std::string cce_band_text(const GameCceBand& band, const ProfileEvaluation& learned);

/// `smg learn` on stdout and learn.json; `final_values` evaluates the final policy. The policy
/// itself is in policy.json (policy_json), not here.
/// "nashconv_bound" (the final policy's) after "evaluation" when there is a bound.
Json learning_json(const Scenario& scenario, const StorageGame& game, const StorageLearning& result,
                   const ProfileEvaluation& final_values, const Json& metadata,
                   const std::optional<RelaxationBound>& bound = std::nullopt,
                   const std::optional<GameCceBand>& cce_band = std::nullopt);
/// Streams learning_json's dump(2) and a newline.
void write_learning_json(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                         const StorageLearning& result, const ProfileEvaluation& final_values,
                         const Json& metadata, const std::optional<RelaxationBound>& bound = std::nullopt,
                   const std::optional<GameCceBand>& cce_band = std::nullopt);
/// `smg learn`'s table on stdout, written row by row (its final-policy rows grow with the stages).
void write_learning_table(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                          const StorageLearning& result, const ProfileEvaluation& final_values,
                          const std::optional<RelaxationBound>& bound = std::nullopt,
                          const std::optional<GameCceBand>& cce_band = std::nullopt);
/// learn --out's storage_profile.csv (with storage or own generation): per class, t and level
/// `class,count,bmax,t,level,omega,e,probability,soc,charge,discharge,lost,curtailed,generation,
/// storage_cost,price,loss_value` (1-based class, t, level; a member's expectations given e^t).
void write_storage_profile(const std::filesystem::path& file, const StorageGame& game,
                           const std::vector<StorageProfileRow>& rows);
/// learn --out. Collective when the learning is sharded (StorageLearning::sharded: each process
/// holds only its classes): every process calls it, rank 0 writes the folder and the others send
/// their classes' policy to it block by block as it writes policy.json, policy.csv and
/// storage_profile.csv (policy_blocks.hpp), so that no process holds the whole policy; the others
/// write nothing (`metadata` is not read there).
void write_learning_files(const std::filesystem::path& dir, const Scenario& scenario, const StorageGame& game,
                          const StorageLearning& result, const ProfileEvaluation& final_values,
                          const Json& metadata, const std::optional<RelaxationBound>& bound = std::nullopt,
                   const std::optional<GameCceBand>& cce_band = std::nullopt);

/// `smg evaluate` on stdout; "nashconv_bound" after "nashconv" when there is a bound.
Json evaluate_json(const Scenario& scenario, const StorageGame& game, const ProfileEvaluation& e,
                   const std::optional<NashConvResult>& nc, const Json& metadata,
                   const std::optional<RelaxationBound>& bound = std::nullopt);
/// Streams evaluate_json's dump(2) and a newline.
void write_evaluate_json(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                         const ProfileEvaluation& e, const std::optional<NashConvResult>& nc, const Json& metadata,
                         const std::optional<RelaxationBound>& bound = std::nullopt);
/// `smg evaluate`'s table on stdout, written row by row (a row per stage game).
void write_evaluate_table(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                          const ProfileEvaluation& e, const std::optional<NashConvResult>& nc,
                          const std::optional<RelaxationBound>& bound = std::nullopt);

}  // namespace smg
