#include "smg/io/solution_files.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "smg/io/atomic_file.hpp"
#include "smg/io/solution_json.hpp"

namespace smg {
namespace {

std::string opt(const std::optional<double>& v) { return v ? fmt::format("{}", *v) : std::string(); }

void write_stages_csv(std::ostream& out, const DemandGameSolution& s) {
  fmt::print(out, "t,omega,e,probability,total_demand,price,controllable,potential,ne_gap\n");
  for (const StageOutcome& o : s.outcomes)
    fmt::print(out, "{},{},{},{},{},{},{},{},{}\n", o.t + 1, o.omega, o.e, o.probability, o.total_demand, o.price,
               o.controllable, opt(o.potential), opt(o.ne_gap));
}

// One row per user: θ, the value V̂_i, then d*(t, ω) for every stage game.
void write_demands_csv(std::ostream& out, const Scenario& scenario, const DemandGameSolution& s) {
  fmt::print(out, "user,theta,value");
  for (const StageOutcome& o : s.outcomes) fmt::print(out, ",t{}_omega{}", o.t + 1, o.omega);
  out << '\n';
  const int S = static_cast<int>(s.outcomes.size());
  std::string line;
  for (std::size_t i = 0; i < s.users; ++i) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{},{},{}", i + 1, scenario.users.theta[i], s.values[i]);
    for (int k = 0; k < S; ++k) fmt::format_to(std::back_inserter(line), ",{}", s.demand(k, i));
    line += '\n';
    out << line;
  }
}

// NumPy .npy (format 1.0), shape (T, L, n), the smallest integer type that holds the profile.
void write_demands_npy(std::ostream& out, const DemandGameSolution& s) {
  s.demands.visit([&](const auto* d) {
    using Stored = std::remove_cv_t<std::remove_pointer_t<decltype(d)>>;
    const std::size_t count = s.demands.stage_games() * s.demands.users();
    const auto [lo, hi] = std::minmax_element(d, d + count);
    const bool bytes = *lo >= 0 && *hi <= std::numeric_limits<std::uint8_t>::max();
    const bool shorts =
        *lo >= std::numeric_limits<std::int16_t>::min() && *hi <= std::numeric_limits<std::int16_t>::max();
    std::string header = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}, {}, {}), }}",
                                     bytes    ? "|u1"
                                     : shorts ? "<i2"
                                              : "<i4",
                                     s.stages, s.levels, s.users);
    const std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header += '\n';
    out.write("\x93NUMPY\x01\x00", 8);
    const auto len = static_cast<std::uint16_t>(header.size());
    const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
    out.write(len_bytes, 2);
    out << header;
    // Little-endian machine, as the header says: the stored bytes are written as they are
    // when their type is the file's, else converted chunk by chunk.
    auto write_as = [&](auto type) {
      using T = decltype(type);
      if constexpr (std::is_same_v<T, Stored>) {
        out.write(reinterpret_cast<const char*>(d), static_cast<std::streamsize>(count * sizeof(T)));
      } else {
        constexpr std::size_t kChunk = 1 << 16;
        std::vector<T> buffer(kChunk);
        for (std::size_t start = 0; start < count; start += kChunk) {
          const std::size_t end = std::min(count, start + kChunk);
          std::transform(d + start, d + end, buffer.begin(), [](Stored v) { return static_cast<T>(v); });
          out.write(reinterpret_cast<const char*>(buffer.data()),
                    static_cast<std::streamsize>((end - start) * sizeof(T)));
        }
      }
    };
    if (bytes)
      write_as(std::uint8_t{});
    else if (shorts)
      write_as(std::int16_t{});
    else
      write_as(std::int32_t{});
  });
}

// Iteration, the user who updated (1-based, empty when converged), max ΔV, potentials, ΔV_i.
void write_fip_trace_csv(std::ostream& out, const DemandGameSolution& s) {
  const FipTrace& f = *s.fip;
  const bool per_user = !f.delta_v.empty();
  fmt::print(out, "iteration,updated_user,max_delta_v,expected_potential,potential_sum");
  if (per_user)
    for (std::size_t i = 0; i < s.users; ++i) fmt::print(out, ",dv_{}", i + 1);
  out << '\n';
  std::string line;
  for (std::int64_t k = 0; k < f.iterations; ++k) {
    line.clear();
    const std::int64_t u = f.updated_user[k];
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{}", k + 1, u < 0 ? std::string() : std::to_string(u + 1),
                   f.max_delta_v[k], f.expected_potential[k], f.potential_sum[k]);
    if (per_user)
      for (std::size_t i = 0; i < s.users; ++i)
        fmt::format_to(std::back_inserter(line), ",{}", f.delta_v[k * s.users + i]);
    line += '\n';
    out << line;
  }
}

}  // namespace

void write_solution_files(const std::filesystem::path& target, const Scenario& scenario,
                          const DemandGameSolution& solution) {
  OutputDirectory out(target);
  const std::filesystem::path& dir = out.path();
  write_file_atomically(dir / "summary.json", solution_json(scenario, solution, false).dump(2) + "\n");
  write_file_atomically(dir / "stages.csv", [&](std::ostream& out) { write_stages_csv(out, solution); });
  if (solution.has_profiles()) {
    if (solution.users <= kDemandsCsvLimit)
      write_file_atomically(dir / "demands.csv",
                            [&](std::ostream& out) { write_demands_csv(out, scenario, solution); });
    write_file_atomically(dir / "demands.npy", [&](std::ostream& out) { write_demands_npy(out, solution); });
  }
  if (solution.fip)
    write_file_atomically(dir / "fip_trace.csv", [&](std::ostream& out) { write_fip_trace_csv(out, solution); });
  out.commit();
}

}  // namespace smg
