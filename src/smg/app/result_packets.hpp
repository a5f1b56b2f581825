#pragma once
// The jobs' results as bytes and back (util/packet.hpp), every field but the callbacks, for
// Python's pickle (smg.PriceResult, smg.LearnResult, smg.Evaluation): a worker process returns
// its result and the caller's copy writes the same files, bit for bit. The bytes begin with the
// result's kind and a format number; they are for another process of the same smg build, not a
// file format (the result files are that). Each unpack throws smg::Error on bytes that are not a
// whole packet of its kind. result_packets_test.cpp checks that every field comes back.

#include <cstddef>
#include <span>
#include <vector>

#include "smg/app/evaluate.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/price.hpp"
#include "smg/util/packet.hpp"

namespace smg {

void pack(PacketWriter& out, const DemandGameSolution& solution);
void unpack(PacketReader& in, DemandGameSolution& solution);

}  // namespace smg

namespace smg::app {

std::vector<std::byte> pack_price_result(const PriceResult& result);
PriceResult unpack_price_result(std::span<const std::byte> bytes);

/// Without its StorageGame, which the unpacking side builds again from the scenario
/// (storage_game(scenario), as learn() did) and hands in.
std::vector<std::byte> pack_learn_result(const LearnResult& result);
LearnResult unpack_learn_result(std::span<const std::byte> bytes, StorageGame game);

std::vector<std::byte> pack_evaluate_result(const EvaluateResult& result);
EvaluateResult unpack_evaluate_result(std::span<const std::byte> bytes);

}  // namespace smg::app
