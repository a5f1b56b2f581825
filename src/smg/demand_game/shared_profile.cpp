#include "smg/demand_game/shared_profile.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {
namespace {

// At most this many bytes go to rank 0 in one gather (ProcessGroup::gather_to_root).
constexpr std::size_t kChunkBytes = std::size_t{1} << 24;

// Entries of `width` bytes: process r's parts[r].count of them at `mine` go to rank 0, which
// calls take(chunk) with them in process order, at most kChunkBytes per process and call.
void gather_entries(const ProcessGroup& group, const std::vector<ProcessPart>& parts, std::size_t width,
                    const std::byte* mine, const std::function<void(std::span<const std::byte>)>& take) {
  const std::size_t R = parts.size(), me = static_cast<std::size_t>(group.rank());
  SMG_CHECK(R == static_cast<std::size_t>(group.size()), "{} parts for {} processes", R, group.size());
  const std::size_t chunk = std::max<std::size_t>(1, kChunkBytes / width);
  std::vector<std::byte> buffer;
  std::vector<std::size_t> counts(R);
  for (std::size_t r = 0; r < R; ++r) {  // process r's part, chunk by chunk, to rank 0
    const auto count = static_cast<std::size_t>(parts[r].count);
    for (std::size_t at = 0; at < count; at += chunk) {
      const std::size_t bytes = std::min(chunk, count - at) * width;
      std::fill(counts.begin(), counts.end(), 0);
      counts[r] = bytes;
      if (r == 0 && group.root()) {  // rank 0's own part needs no message
        take(std::span(mine + at * width, bytes));
        continue;
      }
      if (r == 0) continue;
      const std::span<const std::byte> piece = me == r ? std::span(mine + at * width, bytes) : std::span<const std::byte>();
      if (group.root()) buffer.resize(bytes);
      group.gather_to_root(piece, counts, std::span(buffer.data(), group.root() ? bytes : 0));
      if (group.root()) take(buffer);
    }
  }
}

std::byte* profile_bytes(DemandProfile& d) {
  return d.visit([](auto* p) { return reinterpret_cast<std::byte*>(p); });
}
const std::byte* profile_bytes(const DemandProfile& d) {
  return d.visit([](const auto* p) { return reinterpret_cast<const std::byte*>(p); });
}

}  // namespace

void gather_profiles(DemandGameSolution& solution) {
  if (!solution.profiles_shared()) return;
  const ProcessGroup& group = *solution.group;
  const std::size_t n = solution.users, S = solution.demands.stage_games();
  const std::size_t width = solution.demands.bytes_per_demand();
  DemandProfile whole;
  LargeBuffer<double> values;
  std::int32_t largest = 0;
  if (group.root()) {
    largest = width == 1 ? std::numeric_limits<std::uint8_t>::max()
              : width == 2 ? std::numeric_limits<std::uint16_t>::max()
                           : std::numeric_limits<std::int32_t>::max();
    whole = DemandProfile(S, n, largest);
    values = LargeBuffer<double>(n);
  }
  const std::size_t mine = static_cast<std::size_t>(solution.parts[static_cast<std::size_t>(group.rank())].count);
  const std::byte* from = profile_bytes(solution.demands);
  std::byte* to = group.root() ? profile_bytes(whole) : nullptr;
  std::size_t at = 0;
  for (std::size_t s = 0; s < S; ++s)
    gather_entries(group, solution.parts, width, from + s * mine * width, [&](std::span<const std::byte> chunk) {
      std::copy(chunk.begin(), chunk.end(), to + at);
      at += chunk.size();
    });
  at = 0;
  auto* into = group.root() ? reinterpret_cast<std::byte*>(values.data()) : nullptr;
  gather_entries(group, solution.parts, sizeof(double), reinterpret_cast<const std::byte*>(solution.values.data()),
                 [&](std::span<const std::byte> chunk) {
                   std::copy(chunk.begin(), chunk.end(), into + at);
                   at += chunk.size();
                 });
  solution.demands = std::move(whole);
  solution.values = std::move(values);
  solution.parts.clear();
  solution.group = nullptr;
}

std::pair<std::int32_t, std::int32_t> demand_range(const DemandGameSolution& solution) {
  std::int32_t lo = std::numeric_limits<std::int32_t>::max(), hi = std::numeric_limits<std::int32_t>::min();
  solution.demands.visit([&](const auto* d) {
    const std::size_t count = solution.demands.stage_games() * solution.demands.users();
    for (std::size_t k = 0; k < count; ++k) {
      lo = std::min<std::int32_t>(lo, d[k]);
      hi = std::max<std::int32_t>(hi, d[k]);
    }
  });
  if (!solution.profiles_shared()) return {lo, hi};
  const ProcessGroup& group = *solution.group;
  const auto R = static_cast<std::size_t>(group.size());
  std::vector<double> all(2 * R);  // int32 values are exact as doubles
  const double mine[2] = {static_cast<double>(lo), static_cast<double>(hi)};
  group.all_gather(mine, std::vector<std::size_t>(R, 2), all);
  for (std::size_t r = 0; r < R; ++r) {
    lo = std::min(lo, static_cast<std::int32_t>(all[2 * r]));
    hi = std::max(hi, static_cast<std::int32_t>(all[2 * r + 1]));
  }
  return {lo, hi};
}

void stream_demands(const DemandGameSolution& solution, const std::function<void(std::span<const std::byte>)>& write) {
  const std::size_t width = solution.demands.bytes_per_demand();
  const std::byte* bytes = profile_bytes(solution.demands);
  if (!solution.profiles_shared()) {
    const std::size_t total = solution.demands.stage_games() * solution.demands.users() * width;
    for (std::size_t at = 0; at < total; at += kChunkBytes)
      write(std::span(bytes + at, std::min(kChunkBytes, total - at)));
    return;
  }
  const ProcessGroup& group = *solution.group;
  const auto mine = static_cast<std::size_t>(solution.parts[static_cast<std::size_t>(group.rank())].count);
  for (std::size_t s = 0; s < solution.demands.stage_games(); ++s)
    gather_entries(group, solution.parts, width, bytes + s * mine * width, write);
}

void stream_values(const DemandGameSolution& solution, const std::function<void(std::span<const double>)>& write) {
  auto as_doubles = [&](std::span<const std::byte> chunk) {
    write(std::span(reinterpret_cast<const double*>(chunk.data()), chunk.size() / sizeof(double)));
  };
  const auto* bytes = reinterpret_cast<const std::byte*>(solution.values.data());
  if (!solution.profiles_shared()) {
    const std::size_t total = solution.values.size() * sizeof(double);
    for (std::size_t at = 0; at < total; at += kChunkBytes)
      as_doubles(std::span(bytes + at, std::min(kChunkBytes, total - at)));
    return;
  }
  gather_entries(*solution.group, solution.parts, sizeof(double), bytes, as_doubles);
}

}  // namespace smg
