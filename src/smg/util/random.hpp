#pragma once
// Seeded random numbers with the same bytes on every platform: std::mt19937_64 is fully
// specified by the standard, the std distributions are not, so the mappings are ours.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>

namespace smg {

/// The seed of stream `index` of a family seeded by `seed` (SplitMix64 of their combination), so that parallel
/// work items draw independent, reproducible streams whatever the number of threads.
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A counter-based engine: draw j of the stream keyed `key` is stream_seed(key, j), so a stream
/// is a key and a counter: creating one costs nothing, and any work item can draw its own stream
/// (e.g. class c at iteration k keyed by (seed, k, c)) whatever order the items run in.
class CounterEngine {
 public:
  explicit CounterEngine(std::uint64_t key) : key_(key) {}
  std::uint64_t operator()() { return stream_seed(key_, counter_++); }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

/// The key of stream (a, b) of a family seeded by `seed`, e.g. (iteration, class).
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  return stream_seed(stream_seed(seed, a), b);
}

/// Uniforms, integers, binomials and normals (our mappings) over a 64-bit engine: Rng over
/// std::mt19937_64 (a sequential stream), StreamRng over a CounterEngine.
template <class Engine>
class BasicRng {
 public:
  explicit BasicRng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform on [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform integer on [lo, hi] (inclusive), unbiased by rejection.
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi) {
    const std::uint64_t range = static_cast<std::uint64_t>(hi - lo) + 1;
    if (range == 0) return lo + static_cast<std::int64_t>(engine_());  // full 64-bit range
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    std::uint64_t x;
    do x = engine_();
    while (x >= limit);
    return lo + static_cast<std::int64_t>(x % range);
  }

  /// Binomial(n, p) by inversion (our mapping, exact): n ≤ 64 as a sum of Bernoulli draws,
  /// else one uniform searched outwards from the mode (m, m − 1, m + 1, …; any fixed order
  /// of the outcomes gives the exact distribution, this one needs O(√(n·p·(1−p))) steps).
  std::int64_t binomial(std::int64_t n, double p) {
    if (n <= 0 || p <= 0) return 0;
    if (p >= 1) return n;
    if (n <= 64) {
      std::int64_t k = 0;
      for (std::int64_t j = 0; j < n; ++j) k += uniform01() < p ? 1 : 0;
      return k;
    }
    const double q = 1 - p, N = static_cast<double>(n);
    const std::int64_t mode = std::min(n, static_cast<std::int64_t>(std::floor((N + 1) * p)));
    const double M = static_cast<double>(mode);
    const double at_mode = std::exp(std::lgamma(N + 1) - std::lgamma(M + 1) - std::lgamma(N - M + 1) + M * std::log(p) +
                                    (N - M) * std::log(q));
    double u = uniform01() - at_mode;
    if (u < 0) return mode;
    std::int64_t down = mode, up = mode;
    double pdown = at_mode, pup = at_mode;
    while (down > 0 || up < n) {
      if (down > 0) {  // pmf(k − 1) = pmf(k)·k/(n − k + 1)·q/p
        pdown *= static_cast<double>(down) / static_cast<double>(n - down + 1) * q / p;
        --down;
        if ((u -= pdown) < 0) return down;
      }
      if (up < n) {  // pmf(k + 1) = pmf(k)·(n − k)/(k + 1)·p/q
        pup *= static_cast<double>(n - up) / static_cast<double>(up + 1) * p / q;
        ++up;
        if ((u -= pup) < 0) return up;
      }
    }
    return mode;  // u within rounding of 1
  }

  /// Standard normal by the Box–Muller transform (one of the pair is used).
  double normal() {
    double u1;
    do u1 = uniform01();
    while (u1 <= 0.0);
    const double u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

  /// The engine's whole state as text (std::mt19937_64's words, exact integers), for a journal:
  /// an engine given it by set_state draws what this one draws next.
  std::string state() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  /// False (and the engine unchanged) when `text` is not a state().
  bool set_state(const std::string& text) {
    std::istringstream in(text);
    Engine engine;
    if (!(in >> engine)) return false;
    engine_ = engine;
    return true;
  }

 private:
  Engine engine_;
};

using Rng = BasicRng<std::mt19937_64>;
using StreamRng = BasicRng<CounterEngine>;

}  // namespace smg
