// The floor of `smg solve FILE --out DIR` for a scenario with one uniform-θ group
// (e.g. scenarios/synthetic_1m.toml): the least work that produces the same demands.npy.
// Draw θ (the same stream as smg), sort once, then per stage game find the greedy's
// threshold τ from the sorted θ and make one pass over the users writing the demand bytes
// and accumulating the values; write the file. No validation, certificate, potential,
// ties (it checks there are none) or other files. bench/floor_ratio.sh runs it beside smg.
//
//   smg_floor FILE OUT.npy [--users N]
#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <boost/sort/spreadsort/float_sort.hpp>
#include <toml++/toml.h>

#include "smg/util/random.hpp"

namespace {

std::vector<double> numbers(const toml::array& a) {
  std::vector<double> out;
  for (const toml::node& v : a) out.push_back(v.value<double>().value());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: smg_floor FILE OUT.npy [--users N]\n");
    return 2;
  }
  const toml::table root = toml::parse_file(argv[1]);
  const std::vector<double> forecast = numbers(*root["renewables"]["forecast"].as_array());
  const std::vector<double> levels = numbers(*root["renewables"]["levels"].as_array());
  std::vector<std::vector<double>> q;
  for (const toml::node& row : *root["renewables"]["transition"].as_array()) q.push_back(numbers(*row.as_array()));
  const double alpha = root["pricing"]["alpha"].value<double>().value();
  const double beta = root["pricing"]["beta"].value<double>().value();
  const double gamma1 = root["pricing"]["gamma1"].value<double>().value();
  const double gamma2 = root["pricing"]["gamma2"].value<double>().value();
  const toml::table& group = *root["users"][0].as_table();
  auto n = static_cast<std::size_t>(group["count"].value<std::int64_t>().value());
  if (argc == 5 && std::strcmp(argv[3], "--users") == 0) n = std::strtoull(argv[4], nullptr, 10);
  const auto dmax = static_cast<int>(group["dmax"].value<std::int64_t>().value());
  const double low = group["theta"]["low"].value<double>().value();
  const double high = group["theta"]["high"].value<double>().value();
  const auto seed = group["theta"]["seed"].value<std::uint64_t>().value();
  const std::size_t T = forecast.size(), L = levels.size(), S = T * L;

  // θ, as Population::from_groups draws it.
  std::vector<double> theta(n);
  smg::Rng rng(seed);
  for (double& t : theta) t = low + (high - low) * rng.uniform01();
  std::vector<double> sorted = theta;
  boost::sort::spreadsort::float_sort(sorted.begin(), sorted.end());  // ascending

  // Reach probabilities from the uniform p¹.
  std::vector<double> reach(S, 0.0);
  for (std::size_t l = 0; l < L; ++l) reach[l] = 1.0 / static_cast<double>(L);
  for (std::size_t t = 0; t + 1 < T; ++t)
    for (std::size_t from = 0; from < L; ++from)
      for (std::size_t to = 0; to < L; ++to) reach[(t + 1) * L + to] += reach[t * L + from] * q[from][to];

  // The profile on huge pages where the system allows, and not zero-filled.
  const std::size_t huge = std::size_t{2} << 20, bytes = (S * n + huge - 1) / huge * huge;
  auto* demands = static_cast<std::uint8_t*>(std::aligned_alloc(huge, bytes));
  madvise(demands, bytes, MADV_HUGEPAGE);
  std::vector<double> values(n, 0.0);
  for (std::size_t s = 0; s < S; ++s) {
    const double e = forecast[s / L] + levels[s % L];
    const double a = alpha / (static_cast<double>(n) * e + gamma1), b = beta / (e + gamma2);
    // N(y): units θ − a·k > y, by one binary search per level in the sorted θ.
    auto units_above = [&](double y) {
      std::int64_t count = 0;
      for (int k = 1; k <= dmax; ++k) {
        const double shift = a * k;
        count += sorted.end() - std::partition_point(sorted.begin(), sorted.end(),
                                                     [&](double t) { return !(t - shift > y); });
      }
      return count;
    };
    // M = min{m : N(b + a·m) ≤ m}, then τ = the M-th largest unit value.
    std::int64_t lo = 0, hi = static_cast<std::int64_t>(n) * dmax;
    while (lo < hi) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      if (units_above(b + a * static_cast<double>(mid)) <= mid)
        hi = mid;
      else
        lo = mid + 1;
    }
    const std::int64_t m = lo;
    double tau_lo = b, tau_hi = sorted.back();  // N(tau_lo) ≥ m > N(tau_hi)
    for (int it = 0; it < 200 && m > 0; ++it) {
      const double mid = tau_lo + (tau_hi - tau_lo) / 2;
      if (mid <= tau_lo || mid >= tau_hi) break;
      (units_above(mid) < m ? tau_hi : tau_lo) = mid;
    }
    const double tau = m > 0 ? tau_hi : sorted.back();  // every unit ≥ τ is taken (no ties)
    const double p = reach[s], price = a * static_cast<double>(m) + b;
    std::uint8_t* out = demands + s * n;
    std::int64_t total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      int d = 0;
      for (int k = 1; k <= dmax; ++k) d += theta[i] - a * k >= tau;
      out[i] = static_cast<std::uint8_t>(d);
      total += d;
      values[i] += p * (theta[i] - price) * d;
    }
    if (total != m) std::fprintf(stderr, "stage game %zu: ties at τ, the floor's profile is not the greedy's\n", s);
  }

  std::string header = "{'descr': '|u1', 'fortran_order': False, 'shape': (" + std::to_string(T) + ", " +
                       std::to_string(L) + ", " + std::to_string(n) + "), }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::ofstream file(argv[2], std::ios::binary);
  file.write("\x93NUMPY\x01\x00", 8);
  const char len[2] = {static_cast<char>(header.size() & 0xff), static_cast<char>(header.size() >> 8)};
  file.write(len, 2);
  file << header;
  file.write(reinterpret_cast<const char*>(demands), static_cast<std::streamsize>(S * n));
  double sum = 0;
  for (double v : values) sum += v;
  std::printf("users %zu, stage games %zu, sum of values %.17g\n", n, S, sum);
  return file ? 0 : 1;
}
