#include "smg/util/reproducible_sum.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

__extension__ using Int128 = __int128;

constexpr std::int64_t kNoTerm = std::numeric_limits<std::int64_t>::min();  // an entry without a nonzero term
constexpr double kTwo32 = 4294967296.0, kTwo64 = kTwo32 * kTwo32;
constexpr std::int64_t kMostRows = std::int64_t{1} << 31;

/// Consecutive rows of one part: what one thread adds (threads add integers, so how the rows
/// are cut does not change a bit).
struct Chunk {
  const double* x = nullptr;
  std::size_t rows = 0;
};
constexpr std::size_t kChunkRows = 1024;
constexpr std::size_t kParallelTerms = std::size_t{1} << 16;  // threads from this many terms on

std::vector<Chunk> chunks_of(std::span<const std::span<const double>> parts, std::size_t entries,
                             std::int64_t& rows) {
  std::vector<Chunk> chunks;
  rows = 0;
  for (const std::span<const double> part : parts) {
    SMG_CHECK(entries > 0 ? part.size() % entries == 0 : part.empty(), "a part of {} numbers in rows of {}",
              part.size(), entries);
    const std::size_t n = entries > 0 ? part.size() / entries : 0;
    for (std::size_t j = 0; j < n; j += kChunkRows)
      chunks.push_back({part.data() + j * entries, std::min(kChunkRows, n - j)});
    rows += static_cast<std::int64_t>(n);
  }
  return chunks;
}

/// The largest binary exponent E (|x| < 2^E) of each entry's terms on this process, kNoTerm
/// where all are 0.
std::vector<std::int64_t> largest_exponents(const std::vector<Chunk>& chunks, std::size_t entries, bool parallel) {
  std::vector<double> largest(chunks.size() * entries, 0.0);  // per chunk
  parallel_for(0, static_cast<std::int64_t>(chunks.size()), parallel, [&](std::int64_t c) {
    const Chunk& chunk = chunks[static_cast<std::size_t>(c)];
    double* most = largest.data() + static_cast<std::size_t>(c) * entries;
    for (std::size_t j = 0; j < chunk.rows; ++j)
      for (std::size_t e = 0; e < entries; ++e) {
        const double x = chunk.x[j * entries + e];
        SMG_CHECK(std::isfinite(x), "a term of entry {} is {}", e, x);
        most[e] = std::max(most[e], std::abs(x));
      }
  });
  std::vector<std::int64_t> exponent(entries, kNoTerm);
  for (std::size_t e = 0; e < entries; ++e) {
    double most = 0;
    for (std::size_t c = 0; c < chunks.size(); ++c) most = std::max(most, largest[c * entries + e]);
    if (most > 0) {
      int E = 0;
      (void)std::frexp(most, &E);  // most = f·2^E, ½ ≤ f < 1
      exponent[e] = E;
    }
  }
  return exponent;
}

/// y = x / u (|y| < 2^96) truncated toward zero, added to the three 32-bit limbs (each with
/// y's sign). Every step is exact: scalings by powers of two, and conversions to int64, which
/// truncate toward zero and leave the bits below the cut in the remainder.
inline void add_on_grid(double y, std::int64_t* limbs) {
  const auto high = static_cast<std::int64_t>(y * (1 / kTwo64));  // |high| < 2^32
  const double rest = y - static_cast<double>(high) * kTwo64;     // y's bits below 2^64, y's sign
  const auto middle = static_cast<std::int64_t>(rest * (1 / kTwo32));
  limbs[0] += static_cast<std::int64_t>(rest - static_cast<double>(middle) * kTwo32);  // the fraction cut off
  limbs[1] += middle;
  limbs[2] += high;
}

}  // namespace

void reproducible_sums(const ProcessGroup& group, std::span<const std::span<const double>> parts,
                       std::span<double> totals) {
  const std::size_t entries = totals.size();
  std::int64_t rows = 0;
  const std::vector<Chunk> chunks = chunks_of(parts, entries, rows);
  const bool parallel = chunks.size() > 1 && static_cast<std::size_t>(rows) * entries >= kParallelTerms;
  std::vector<std::int64_t> exponent = largest_exponents(chunks, entries, parallel);
  group.max(exponent);

  // x / u_e = x·2^(bits − E_e): one multiplication by a power of two when it is a double
  // (E_e ≥ −927), else ldexp; either is exact for every term of at least one grid step.
  std::vector<double> scale(entries, 0.0);
  std::vector<char> by_ldexp(entries, 0);
  for (std::size_t e = 0; e < entries; ++e) {
    if (exponent[e] == kNoTerm) continue;
    const std::int64_t shift = kReproducibleSumBits - exponent[e];
    by_ldexp[e] = shift > 1023;
    scale[e] = by_ldexp[e] ? 0 : std::ldexp(1.0, static_cast<int>(shift));
  }
  std::vector<std::int64_t> chunk_limbs(chunks.size() * 3 * entries, 0);  // three limbs per entry, per chunk
  parallel_for(0, static_cast<std::int64_t>(chunks.size()), parallel, [&](std::int64_t c) {
    const Chunk& chunk = chunks[static_cast<std::size_t>(c)];
    std::int64_t* limbs = chunk_limbs.data() + static_cast<std::size_t>(c) * 3 * entries;
    for (std::size_t j = 0; j < chunk.rows; ++j)
      for (std::size_t e = 0; e < entries; ++e) {
        const double x = chunk.x[j * entries + e];
        if (x == 0) continue;
        add_on_grid(by_ldexp[e] ? std::ldexp(x, static_cast<int>(kReproducibleSumBits - exponent[e])) : x * scale[e],
                    limbs + 3 * e);
      }
  });
  // The chunks' limbs, then the rows (to check the limbs cannot overflow), summed over the processes.
  std::vector<std::int64_t> limbs(3 * entries + 1, 0);
  for (std::size_t c = 0; c < chunks.size(); ++c)
    for (std::size_t k = 0; k < 3 * entries; ++k) limbs[k] += chunk_limbs[c * 3 * entries + k];
  limbs[3 * entries] = rows;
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
