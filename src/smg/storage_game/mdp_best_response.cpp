#include "smg/storage_game/mdp_best_response.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "smg/model/error.hpp"
#include "smg/util/parallel.hpp"

namespace smg {

double mdp_best_response(const StorageGame& game, std::size_t i, const double* belief, std::int32_t* actions,
                         MdpWorkspace& work) {
  const int T = game.stages(), L = game.levels(), B = game.storage_levels(i);
  const int bmax = B - 1, dmin = game.dmin(i), dmax = game.dmax(i);
  // c ≤ b + d ≤ bmax + dmax: H beyond that is never used (cmax may be far larger).
  const int cmax = std::min(game.cmax(i), bmax + dmax);
  work.utility.resize(static_cast<std::size_t>(cmax + 1));
  for (int c = 0; c <= cmax; ++c) work.utility[static_cast<std::size_t>(c)] = game.utility(i, c);
  const double* H = work.utility.data();
  const std::size_t width = static_cast<std::size_t>(L * B);
  work.value_next.assign(width, 0.0);  // V_{t+1}(l, b); 0 after the last stage
  work.value_now.assign(width, 0.0);
  work.continuation.assign(static_cast<std::size_t>(B), 0.0);
  // With s = b + d available, c ∈ [max(0, s − bmax), min(cmax, s)] and b' = s − c, so the
  // best consumption depends on s only: g(s) = max_c H(c) + E V(e', s − c). Then the best
  // action at b maximises −P·d + g(b + d) over d: O(B·(D + B)) instead of O(B·D·B).
  const int smax = bmax + dmax;
  work.best_given_available.resize(static_cast<std::size_t>(smax + 1));
  work.consumption_given_available.resize(static_cast<std::size_t>(smax + 1));
  constexpr double kTie = 1e-12;
  for (int t = T - 1; t >= 0; --t) {
    for (int l = 0; l < L; ++l) {
      // E[V_{t+1}(e', b') | e] for every b'
      std::fill(work.continuation.begin(), work.continuation.end(), 0.0);
      if (t + 1 < T)
        for (int to = 0; to < L; ++to) {
          const double q = game.chain().transition(t, l, to);
          if (q > 0)
            for (int b = 0; b < B; ++b)
              work.continuation[static_cast<std::size_t>(b)] +=
                  q * work.value_next[static_cast<std::size_t>(to * B + b)];
        }
      for (int avail = dmin; avail <= smax; ++avail) {
        const int lo = std::max(0, avail - bmax), hi = std::min(cmax, avail);
        double best = -std::numeric_limits<double>::infinity();
        int best_c = lo;
        for (int c = lo; c <= hi; ++c) {
          const double v = H[c] + work.continuation[static_cast<std::size_t>(avail - c)];
          if (c == lo || v > best + kTie * (1 + std::abs(best))) best = v, best_c = c;
        }
        work.best_given_available[static_cast<std::size_t>(avail)] = best;  // −∞ if no c fits
        work.consumption_given_available[static_cast<std::size_t>(avail)] = best_c;
      }
      const double a = game.slope(t, l), price_b = game.intercept(t, l);
      const double m = belief[t * L + l];
      for (int b = 0; b < B; ++b) {
        double best = -std::numeric_limits<double>::infinity();
        int best_k = -1, offset = 0;  // local index of (d, lo(d)) at level b
        for (int d = dmin; d <= dmax; ++d) {
          const int avail = b + d;
          const int lo = std::max(0, avail - bmax), hi = std::min(cmax, avail);
          if (lo > hi) continue;
          const double v = work.best_given_available[static_cast<std::size_t>(avail)] - (a * (d + m) + price_b) * d;
          if (best_k < 0 || v > best + kTie * (1 + std::abs(best)))
            best = v, best_k = offset + work.consumption_given_available[static_cast<std::size_t>(avail)] - lo;
          offset += hi - lo + 1;
        }
        work.value_now[static_cast<std::size_t>(l * B + b)] = best;
        actions[(t * L + l) * B + b] = best_k;
      }
    }
    work.value_next.swap(work.value_now);
  }
  double value = 0;
  for (int l = 0; l < L; ++l)
    value += game.chain().initial()[l] * work.value_next[static_cast<std::size_t>(l * B + game.initial_storage(i))];
  return value;
}

std::vector<double> mdp_best_responses(const StorageGame& game, const std::vector<double>& beliefs,
                                       PurePolicy& policy) {
  const std::size_t n = game.classes();
  const std::size_t S = static_cast<std::size_t>(game.stages() * game.levels());
  SMG_CHECK(beliefs.size() == n * S, "{} beliefs for {} classes × {} stage games", beliefs.size(), n, S);
  policy.action.resize(game.states());
  std::vector<double> values(n);
  const auto classes = static_cast<std::int64_t>(n);
  ParallelErrors errors;
#pragma omp parallel if (classes >= kParallelUsers)
  {
    MdpWorkspace work;
#pragma omp for schedule(static)
    for (std::int64_t ii = 0; ii < classes; ++ii)
      errors.run([&] {
        const auto i = static_cast<std::size_t>(ii);
        values[i] = mdp_best_response(game, i, beliefs.data() + i * S,
                                      policy.action.data() + game.state_index(i, 0, 0, 0), work);
      });
  }
  errors.rethrow();
  return values;
}

}  // namespace smg
