#include "smg/util/reproducible_sum.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {
namespace {

__extension__ using Int128 = __int128;

constexpr std::int64_t kNoTerm = std::numeric_limits<std::int64_t>::min();  // an entry without a nonzero term
constexpr double kTwo32 = 4294967296.0, kTwo64 = kTwo32 * kTwo32;
constexpr std::int64_t kMostRows = std::int64_t{1} << 31;

/// The largest binary exponent E (|x| < 2^E) of each entry's terms on this process, kNoTerm where all are 0.
std::vector<std::int64_t> largest_exponents(std::span<const std::span<const double>> parts, std::size_t entries,
                                            std::int64_t& rows) {
  std::vector<double> largest(entries, 0.0);
  rows = 0;
  for (const std::span<const double> part : parts) {
    SMG_CHECK(entries > 0 ? part.size() % entries == 0 : part.empty(), "a part of {} numbers in rows of {}",
              part.size(), entries);
    for (std::size_t k = 0; k < part.size(); ++k) {
      const double x = part[k];
      SMG_CHECK(std::isfinite(x), "term {} of entry {} is {}", k / entries, k % entries, x);
      largest[k % entries] = std::max(largest[k % entries], std::abs(x));
    }
    if (entries > 0) rows += static_cast<std::int64_t>(part.size() / entries);
  }
  std::vector<std::int64_t> exponent(entries, kNoTerm);
  for (std::size_t e = 0; e < entries; ++e)
    if (largest[e] > 0) {
      int E = 0;
      (void)std::frexp(largest[e], &E);  // largest = f·2^E, ½ ≤ f < 1
      exponent[e] = E;
    }
  return exponent;
}

/// y = x / u (|y| < 2^96) truncated toward zero, added to the three 32-bit limbs with x's sign.
void add_on_grid(double y, std::int64_t* limbs) {
  const double a = std::abs(y);
  const double high = std::floor(a / kTwo64);    // < 2^32; the division by a power of two is exact
  const double rest = a - high * kTwo64;        // exact: the bits of a below 2^64
  const double middle = std::floor(rest / kTwo32);
  const double low = std::floor(rest - middle * kTwo32);  // the fraction of a unit cut off
  const std::int64_t sign = y < 0 ? -1 : 1;
  limbs[0] += sign * static_cast<std::int64_t>(low);
  limbs[1] += sign * static_cast<std::int64_t>(middle);
  limbs[2] += sign * static_cast<std::int64_t>(high);
}

}  // namespace

void reproducible_sums(const ProcessGroup& group, std::span<const std::span<const double>> parts,
                       std::span<double> totals) {
  const std::size_t entries = totals.size();
  std::int64_t rows = 0;
  std::vector<std::int64_t> exponent = largest_exponents(parts, entries, rows);
  group.max(exponent);

  // Three limbs per entry, then the rows (to check the limbs cannot overflow).
  std::vector<std::int64_t> limbs(3 * entries + 1, 0);
  limbs[3 * entries] = rows;
  for (const std::span<const double> part : parts)
    for (std::size_t k = 0; k < part.size(); ++k) {
      const std::size_t e = k % entries;
      if (part[k] == 0) continue;
      // Exact: a power-of-two scaling whose result is a whole number of grid steps or below one.
      const double y = std::ldexp(part[k], static_cast<int>(kReproducibleSumBits - exponent[e]));
      add_on_grid(y, limbs.data() + 3 * e);
    }
  group.sum(limbs);
  SMG_CHECK(limbs[3 * entries] < kMostRows, "a reproducible sum over {} rows (at most {})", limbs[3 * entries],
            kMostRows - 1);

  for (std::size_t e = 0; e < entries; ++e) {
    if (exponent[e] == kNoTerm) {
      totals[e] = 0;
      continue;
    }
    const std::int64_t* l = limbs.data() + 3 * e;
    const Int128 q = Int128{l[0]} + Int128{l[1]} * (Int128{1} << 32) + Int128{l[2]} * (Int128{1} << 64);
    totals[e] = std::ldexp(static_cast<double>(q), static_cast<int>(exponent[e] - kReproducibleSumBits));
  }
}

}  // namespace smg
