#include "smg/results/solution_files.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "smg/demand_game/shared_profile.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

// Real numbers always with a decimal point ("20.0", "1.e+20"; shortest round trip), so that a
// reader such as pandas sees a float column even where every value is whole.
std::string opt(const std::optional<double>& v) { return v ? fmt::format("{:#}", *v) : std::string(); }

void write_stages_csv(std::ostream& out, const DemandGameSolution& s) {
  fmt::print(out, "t,level,omega,e,probability,total_demand,price,controllable,potential,ne_gap\n");
  for (const StageOutcome& o : s.outcomes)
    fmt::print(out, "{},{},{:#},{:#},{:#},{:#},{:#},{:#},{},{}\n", o.t + 1, o.level + 1, o.omega, o.e, o.probability,
               o.total_demand, o.price, o.controllable, opt(o.potential), opt(o.ne_gap));
}

// Long format, one row per user and stage game: user, t, level, ω, d*_i(t, ω).
void write_demands_csv(std::ostream& out, const DemandGameSolution& s) {
  fmt::print(out, "user,t,level,omega,demand\n");
  std::string line;
  for (std::size_t i = 0; i < s.users; ++i) {
    line.clear();
    for (int k = 0; k < static_cast<int>(s.outcomes.size()); ++k) {
      const StageOutcome& o = s.outcomes[static_cast<std::size_t>(k)];
      fmt::format_to(std::back_inserter(line), "{},{},{},{:#},{}\n", i + 1, o.t + 1, o.level + 1, o.omega,
                     s.demand(k, i));
    }
    out << line;
  }
}

// One row per user: θ_i and the value V̂_i.
void write_users_csv(std::ostream& out, const Scenario& scenario, const DemandGameSolution& s) {
  fmt::print(out, "user,theta,value\n");
  for (std::size_t i = 0; i < s.users; ++i) fmt::print(out, "{},{},{}\n", i + 1, scenario.users.theta[i], s.values[i]);
}

// The header of a NumPy .npy file (format 1.0): dtype `descr`, C order, `shape` as "(3, 4)".
void write_npy_header(std::ostream& out, const std::string& descr, const std::string& shape) {
  std::string header = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}", descr, shape);
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  out.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(len_bytes, 2);
  out << header;
}

// The values V̂_i as a 1-d .npy array, streamed from every process's part (collective).
void write_values_npy(std::ostream& out, const DemandGameSolution& s) {
  write_npy_header(out, "<f8", fmt::format("({},)", s.users));
  stream_values(s, [&](std::span<const double> chunk) {
    out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(chunk.size() * sizeof(double)));
  });
}

// Doubles as a 1-d .npy array (little-endian machine, as the header says).
void write_doubles_npy(std::ostream& out, std::span<const double> values) {
  write_npy_header(out, "<f8", fmt::format("({},)", values.size()));
  out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
}

// The profile, shape (T, L, n), the smallest integer type that holds it; streamed from every
// process's part (collective).
void write_demands_npy(std::ostream& out, const DemandGameSolution& s) {
  const auto range = demand_range(s);  // not a structured binding: clang 14 cannot capture one
  const auto lo = range.first, hi = range.second;
  s.demands.visit([&](const auto* stored) {
    using Stored = std::remove_cv_t<std::remove_pointer_t<decltype(stored)>>;
    const bool bytes = lo >= 0 && hi <= std::numeric_limits<std::uint8_t>::max();
    const bool shorts = lo >= std::numeric_limits<std::int16_t>::min() && hi <= std::numeric_limits<std::int16_t>::max();
    write_npy_header(out,
                     bytes    ? "|u1"
                     : shorts ? "<i2"
                              : "<i4",
                     fmt::format("({}, {}, {})", s.stages, s.levels, s.users));
    // Little-endian machine, as the header says: the stored bytes are written as they are
    // when their type is the file's, else converted chunk by chunk.
    auto write_as = [&](auto type) {
      using T = decltype(type);
      stream_demands(s, [&](std::span<const std::byte> chunk) {
        const auto* d = reinterpret_cast<const Stored*>(chunk.data());
        const std::size_t count = chunk.size() / sizeof(Stored);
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
      });
    };
    if (bytes)
      write_as(std::uint8_t{});
    else if (shorts)
      write_as(std::int16_t{});
    else
      write_as(std::int32_t{});
  });
}

// Iteration, the user who updated (1-based, 0 when converged: an integer column), max ΔV, potentials, ΔV_i.
void write_fip_trace_csv(std::ostream& out, const DemandGameSolution& s) {
  const FipTrace& f = *s.fip;
  const bool per_user = !f.delta_v.empty();
  fmt::print(out, "iteration,updated_user,max_delta_v,expected_potential,potential_sum");
  const bool gaps = !f.ne_gap.empty();  // a general game's best-response dynamics
  if (gaps) fmt::print(out, ",ne_gap");
  if (per_user)
    for (std::size_t i = 0; i < s.users; ++i) fmt::print(out, ",dv_{}", i + 1);
  out << '\n';
  std::string line;
  for (std::int64_t k = 0; k < f.iterations; ++k) {
    line.clear();
    const std::int64_t u = f.updated_user[k];
    fmt::format_to(std::back_inserter(line), "{},{},{},{},{}", k + 1, u < 0 ? 0 : u + 1, f.max_delta_v[k],
                   f.expected_potential[k], f.potential_sum[k]);
    if (gaps) fmt::format_to(std::back_inserter(line), ",{}", f.ne_gap[k]);
    if (per_user)
      for (std::size_t i = 0; i < s.users; ++i)
        fmt::format_to(std::back_inserter(line), ",{}", f.delta_v[k * s.users + i]);
    line += '\n';
    out << line;
  }
}

}  // namespace

void write_solution_files(const std::filesystem::path& target, const Scenario& scenario,
                          const DemandGameSolution& solution, const Json& metadata) {
  OutputDirectory out(target);
  const std::filesystem::path& dir = out.path();
  write_file_atomically(dir / "summary.json", [&](std::ostream& out) {
    write_solution_json(out, scenario, solution, false, metadata);
    out << '\n';
  });
  write_file_atomically(dir / "stages.csv", [&](std::ostream& out) { write_stages_csv(out, solution); });
  if (solution.has_profiles()) {
    SMG_CHECK(!solution.profiles_shared() || solution.users > kDemandsCsvLimit,
              "a profile of {} users shared across processes: gather it first", solution.users);
    if (solution.users <= kDemandsCsvLimit) {
      write_file_atomically(dir / "demands.csv", [&](std::ostream& out) { write_demands_csv(out, solution); });
      write_file_atomically(dir / "users.csv", [&](std::ostream& out) { write_users_csv(out, scenario, solution); });
    }
    write_file_atomically(dir / "demands.npy", [&](std::ostream& out) { write_demands_npy(out, solution); });
    write_file_atomically(dir / "theta.npy", [&](std::ostream& out) { write_doubles_npy(out, scenario.users.theta); });
    write_file_atomically(dir / "values.npy", [&](std::ostream& out) { write_values_npy(out, solution); });
  }
  if (solution.fip)
    write_file_atomically(dir / "fip_trace.csv", [&](std::ostream& out) { write_fip_trace_csv(out, solution); });
  out.commit();
}

void gather_profiles_for_outputs(DemandGameSolution& solution, bool per_user_json, bool files) {
  if (per_user_json || (files && solution.users <= kDemandsCsvLimit)) gather_profiles(solution);
}

void share_solution_files(const DemandGameSolution& solution) {
  if (!solution.profiles_shared()) return;
  demand_range(solution);  // the same collectives as write_demands_npy and write_values_npy, in order
  stream_demands(solution, {});
  stream_values(solution, {});
}

}  // namespace smg
