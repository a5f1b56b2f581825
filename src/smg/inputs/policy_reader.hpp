#pragma once
// The policy file's reader (the format: results/storage_files.hpp, docs/storage-game.md), streamed:
// nlohmann::json's SAX interface feeds a handler that checks the structure as it goes and
// writes the probabilities straight into the Policy. Neither the text nor a document of the
// whole file is held: memory is the Policy, a mark per state, and one state's action list.
//
// Keys may come in any order (a JSON object is unordered): the header may follow "policy",
// a state's t, level and b may follow its actions. The errors are today's in-memory reader's,
// in its order: invalid JSON (file:line:column) anywhere first, then the header (format,
// version, users, classes, stages, levels, policy), then the entries in order. A known key
// given twice in one object is refused (the last one won in a document in memory).

#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>

#include "smg/storage_game/storage_game.hpp"

namespace smg {

/// Reads a policy of `game` from `in`; `source` (the file's name) starts every message.
/// Throws smg::Error naming the JSON path (policy[3].states[7].actions[2].p) or the line and
/// column when the input is not a complete, feasible policy of this game (probabilities ≥ 0
/// summing to 1 ±1e-9), or when the policy would not fit in memory.
/// `scenario_sha256`, if given, receives the policy's metadata.scenario_sha256: the SHA-256 of
/// the scenario it was learned for ("" if the file names none).
Policy read_policy(std::istream& in, const std::string& source, const StorageGame& game,
                   std::string* scenario_sha256 = nullptr);
/// The same, keeping only classes [first, last) (a process's classes under mpirun,
/// docs/parallel.md): every class is read and checked, with the same errors, but the result is
/// the policy of game.window(first, last), so that memory is the window's policy and a mark per
/// state of the game.
Policy read_policy(std::istream& in, const std::string& source, const StorageGame& game, std::size_t first,
                   std::size_t last, std::string* scenario_sha256 = nullptr);

/// The longest input read_policy accepts for `game` (64 MB + 4 KB per state and per feasible
/// action: about 50 times what smg learn writes); a longer one is refused as it is read.
std::uint64_t max_policy_bytes(const StorageGame& game);

}  // namespace smg
