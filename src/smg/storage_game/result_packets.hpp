#pragma once
// The storage game's results packed for another process (util/packet.hpp): a learning run
// and its evaluation, so that a run whose processes solved different grid points
// (leader/storage_pricing.cpp) hands every process the best point's equilibrium bit for bit.
// Every field is packed; result_packets_test.cpp checks each one comes back.

#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/packet.hpp"

namespace smg {

void pack(PacketWriter& out, const TrackedState& state);
void unpack(PacketReader& in, TrackedState& state);

void pack(PacketWriter& out, const StageExpectation& stage);
void unpack(PacketReader& in, StageExpectation& stage);

void pack(PacketWriter& out, const SalesTotals& sales);
void unpack(PacketReader& in, SalesTotals& sales);

void pack(PacketWriter& out, const MonteCarloSampling& sampling);
void unpack(PacketReader& in, MonteCarloSampling& sampling);

void pack(PacketWriter& out, const CceGapPoint& point);
void unpack(PacketReader& in, CceGapPoint& point);

void pack(PacketWriter& out, const RelaxationBound& bound);
void unpack(PacketReader& in, RelaxationBound& bound);

void pack(PacketWriter& out, const StorageLearning& learning);
void unpack(PacketReader& in, StorageLearning& learning);

void pack(PacketWriter& out, const ProfileEvaluation& evaluation);
void unpack(PacketReader& in, ProfileEvaluation& evaluation);

}  // namespace smg
