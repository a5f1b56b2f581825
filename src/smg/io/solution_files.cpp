#include "smg/io/solution_files.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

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
  const auto [lo, hi] = std::minmax_element(s.demands.begin(), s.demands.end());
  const bool bytes = *lo >= 0 && *hi <= std::numeric_limits<std::uint8_t>::max();
  const bool shorts =
      *lo >= std::numeric_limits<std::int16_t>::min() && *hi <= std::numeric_limits<std::int16_t>::max();
  const char* descr = bytes ? "|u1" : shorts ? "<i2" : "<i4";
  std::string header = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}, {}, {}), }}", descr,
                                   s.stages, s.levels, s.users);
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  out.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(len_bytes, 2);
  out << header;
  std::vector<char> buffer;
  constexpr std::size_t kChunk = 1 << 20;
  for (std::size_t start = 0; start < s.demands.size(); start += kChunk) {
    const std::size_t end = std::min(s.demands.size(), start + kChunk);
    buffer.clear();
    for (std::size_t k = start; k < end; ++k) {
      const std::int32_t v = s.demands[k];  // little-endian machine, as the header says
      if (bytes)
        buffer.push_back(static_cast<char>(v));
      else if (shorts) {
        const auto x = static_cast<std::int16_t>(v);
        const char* p = reinterpret_cast<const char*>(&x);
        buffer.insert(buffer.end(), p, p + 2);
      } else {
        const char* p = reinterpret_cast<const char*>(&v);
        buffer.insert(buffer.end(), p, p + 4);
      }
    }
    out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  }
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

void write_solution_files(const std::filesystem::path& dir, const Scenario& scenario,
                          const DemandGameSolution& solution) {
  ensure_directory(dir);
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
}

}  // namespace smg
