#include "smg/renewables/chain_estimation.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

ReplicateMatrix matrix_of(std::vector<std::vector<double>> values) {
  ReplicateMatrix m;
  m.values = std::move(values);
  for (std::size_t t = 0; t < m.values[0].size(); ++t) m.stage_labels.push_back("s");
  for (std::size_t r = 0; r < m.values.size(); ++r) m.replicate_labels.push_back("r");
  return m;
}

// By hand: ζ = Jan [12, 24, 36], Feb [16.8, 24, 24], Mar [7.2, 31.2, 48].
// ê = [12, 26.4, 36]; deviations Jan [0, −2.4, 0], Feb [4.8, −2.4, −12], Mar [−4.8, 4.8, 12].
// Levels (5, 0, −5): Jan (0, 0, 0), Feb (+5, 0, −5), Mar (−5, +5, +5).
// Pairs: 0→0 twice, +5→0, 0→−5, −5→+5, +5→+5.
TEST(ChainEstimation, HandMadeMatrixForecastDeviationsCountsAndTransitions) {
  const ReplicateMatrix z = matrix_of({{12, 24, 36}, {16.8, 24, 24}, {7.2, 31.2, 48}});
  ChainEstimationOptions o;
  o.levels = {5, 0, -5};
  const ChainEstimate e = estimate_chain(z, o);
  ASSERT_EQ(e.forecast.size(), 3u);
  EXPECT_NEAR(e.forecast[0], 12, 1e-12);
  EXPECT_NEAR(e.forecast[1], 26.4, 1e-12);
  EXPECT_NEAR(e.forecast[2], 36, 1e-12);
  EXPECT_NEAR(e.deviations[1][2], -12, 1e-12);
  EXPECT_NEAR(e.deviations[2][1], 4.8, 1e-12);
  EXPECT_EQ(e.level_index, (std::vector<std::vector<int>>{{1, 1, 1}, {0, 1, 2}, {2, 0, 0}}));
  ASSERT_EQ(e.counts.size(), 1u);
  EXPECT_EQ(e.counts[0], (std::vector<std::vector<long>>{{1, 1, 0}, {0, 2, 1}, {1, 0, 0}}));
  const Matrix expected = {{0.5, 0.5, 0}, {0, 2.0 / 3, 1.0 / 3}, {1, 0, 0}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(e.transition[0][a][b], expected[a][b], 1e-15) << a << b;
  EXPECT_EQ(e.initial_counts, (std::vector<long>{1, 1, 1}));
  // Mean absolute deviation: (0+2.4+0 + 4.8+2.4+12 + 4.8+4.8+12) / 9 = 43.2 / 9 = 4.8.
  EXPECT_NEAR(e.mean_absolute_deviation, 4.8, 1e-12);

  // Per stage: step 1→2 has 0→0, +5→0, −5→+5; step 2→3 has 0→0, 0→−5, +5→+5.
  o.per_stage = true;
  o.smoothing = 1;
  const ChainEstimate p = estimate_chain(z, o);
  ASSERT_EQ(p.counts.size(), 2u);
  EXPECT_EQ(p.counts[0], (std::vector<std::vector<long>>{{0, 1, 0}, {0, 1, 0}, {1, 0, 0}}));
  EXPECT_EQ(p.counts[1], (std::vector<std::vector<long>>{{1, 0, 0}, {0, 1, 1}, {0, 0, 0}}));
  // Add-1: row −5 of step 2 has no pairs → (0+1)/(0+3) each; row 0 of step 2 → (0+1)/5, 2/5, 2/5.
  for (int b = 0; b < 3; ++b) EXPECT_NEAR(p.transition[1][2][b], 1.0 / 3, 1e-15);
  EXPECT_NEAR(p.transition[1][1][0], 0.2, 1e-15);
  EXPECT_NEAR(p.transition[1][1][2], 0.4, 1e-15);
}

TEST(ChainEstimation, EmptyRowWithoutSmoothingIsAnError) {
  const ReplicateMatrix z = matrix_of({{12, 24, 36}, {16.8, 24, 24}, {7.2, 31.2, 48}});
  ChainEstimationOptions o;
  o.levels = {5, 0, -5};
  o.per_stage = true;
  try {
    estimate_chain(z, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "transition");
    EXPECT_NE(e.detail().find("row of level -5 has no observations at step 2 → 3"), std::string::npos) << e.detail();
  }
  o.smoothing = -1;
  EXPECT_THROW(estimate_chain(z, o), Error);
  o.per_stage = false;
  o.smoothing.reset();
  o.levels = {100, 0, -5};  // nothing near 100
  EXPECT_THROW(estimate_chain(z, o), Error);
  o.levels = {1, 1};
  EXPECT_THROW(estimate_chain(z, o), Error);
}

TEST(ChainEstimation, NearestLevelAndTies) {
  const std::vector<double> levels = {20, 0, -20};
  EXPECT_EQ(nearest_level(levels, 9.9), 1);
  EXPECT_EQ(nearest_level(levels, 10.1), 0);
  EXPECT_EQ(nearest_level(levels, 10), 1);  // tie: nearer 0
  EXPECT_EQ(nearest_level(levels, -10), 1);
  EXPECT_EQ(nearest_level(levels, -1e9), 2);
  EXPECT_EQ(nearest_level({5, -5}, 0), 0);  // tie between ±5: the higher
}

TEST(ChainEstimation, AutomaticLevelsAreSymmetricAtTheMeanAbsoluteDeviation) {
  const ReplicateMatrix z = matrix_of({{12, 24, 36}, {16.8, 24, 24}, {7.2, 31.2, 48}});
  ChainEstimationOptions o;  // K = 3
  ChainEstimate e = estimate_chain(z, o);
  ASSERT_EQ(e.levels.size(), 3u);
  EXPECT_NEAR(e.levels[0], 4.8, 1e-12);
  EXPECT_EQ(e.levels[1], 0);
  EXPECT_NEAR(e.levels[2], -4.8, 1e-12);
  o.round_levels = 5;
  e = estimate_chain(z, o);
  EXPECT_EQ(e.levels, (std::vector<double>{5, 0, -5}));
  o.auto_levels = 4;
  o.smoothing = 1;  // nothing reaches ±7.5
  e = estimate_chain(z, o);
  EXPECT_EQ(e.levels, (std::vector<double>{7.5, 2.5, -2.5, -7.5}));
  o.round_levels = 100;  // m rounds to 0
  EXPECT_THROW(estimate_chain(z, o), Error);
}

// Issue 25.6: on identical replicates the automatic levels came from rounding noise (ê =
// Σζ/R ≠ ζ by ±1e-17) instead of the documented "no spread" error; a huge smoothing λ made
// λ·L overflow and the chain was refused with another option's advice.
TEST(ChainEstimation, IdenticalReplicatesHaveNoSpreadAndHugeSmoothingIsNamed) {
  const ReplicateMatrix z = matrix_of({{0.1, 0.7}, {0.1, 0.7}, {0.1, 0.7}});
  ChainEstimationOptions o;
  o.auto_levels = 3;
  try {
    estimate_chain(z, o);
    ADD_FAILURE() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "auto_levels");
    EXPECT_NE(std::string(e.what()).find("the mean absolute deviation 0 leaves no spread for 3 levels"),
              std::string::npos)
        << e.what();
  }
  ChainEstimationOptions huge;
  huge.levels = {1, 0, -1};
  huge.smoothing = 1e308;
  try {
    estimate_chain(matrix_of({{1, 2}, {2, 1}}), huge);
    ADD_FAILURE() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "smoothing");
    EXPECT_NE(std::string(e.what()).find("is too large for 3 levels: λ·L overflows; must be at most"),
              std::string::npos)
        << e.what();
  }
  huge.smoothing = 1e300;  // large, but λ·L is finite: every row uniform
  const ChainEstimate e = estimate_chain(matrix_of({{1, 2}, {2, 1}}), huge);
  EXPECT_NEAR(e.transition[0][0][0], 1.0 / 3, 1e-12);
}

TEST(ChainEstimation, RowsSumToOneAndPerStageCountsAddUpToPooled) {
  Rng rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const int R = 2 + static_cast<int>(rng.uniform_int(0, 8)), T = 2 + static_cast<int>(rng.uniform_int(0, 9));
    std::vector<std::vector<double>> v(R, std::vector<double>(T));
    for (auto& row : v)
      for (double& x : row) x = 100 * rng.uniform01();
    const ReplicateMatrix z = matrix_of(v);
    ChainEstimationOptions o;
    o.smoothing = 0.5;
    o.auto_levels = 1 + static_cast<int>(rng.uniform_int(0, 4));
    const ChainEstimate pooled = estimate_chain(z, o);
    o.per_stage = true;
    const ChainEstimate staged = estimate_chain(z, o);
    const std::size_t L = pooled.levels.size();
    long pairs = 0;
    for (std::size_t a = 0; a < L; ++a) {
      for (std::size_t b = 0; b < L; ++b) {
        long sum = 0;
        for (const auto& c : staged.counts) sum += c[a][b];
        EXPECT_EQ(sum, pooled.counts[0][a][b]);
        pairs += pooled.counts[0][a][b];
      }
      for (const Matrix& q : staged.transition) {
        double row = 0;
        for (double p : q[a]) row += p;
        EXPECT_NEAR(row, 1, 1e-12);
      }
    }
    EXPECT_EQ(pairs, static_cast<long>(R) * (T - 1));
  }
}

// The source study's procedure done here from the raw text rows, independently of the CSV
// reader and the aggregation: daily energy = Σ max(0, W) × 0.25 h / 1000 by the local date
// written in the stamp, first 7 days of January–June 2012, levels {+m, 0, −m}.
TEST(ChainEstimation, ShippedFileMonthDaysEqualsIndependentComputation) {
  const std::string file = smg::testing::source_path("data/pvdaq/pvdaq_system50_ac_power.csv");
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  std::map<std::string, double> energy;
  std::map<std::string, int> values;
  while (std::getline(in, line)) {
    const std::size_t comma = line.find(',');
    const std::string date = line.substr(0, 10), w = line.substr(comma + 1);
    if (w.empty()) continue;
    energy[date] += std::max(0.0, std::stod(w)) * 0.25 / 1000;
    ++values[date];
  }
  const int R = 6, T = 7;
  std::vector<std::vector<double>> zeta(R, std::vector<double>(T));
  for (int r = 0; r < R; ++r)
    for (int t = 0; t < T; ++t) {
      const std::string date = "2012-0" + std::to_string(r + 1) + "-0" + std::to_string(t + 1);
      ASSERT_EQ(values[date], 96) << date;
      zeta[r][t] = energy[date];
    }
  std::vector<double> forecast(T, 0);
  for (int t = 0; t < T; ++t) {
    for (int r = 0; r < R; ++r) forecast[t] += zeta[r][t] / R;
  }
  double mad = 0;
  for (int r = 0; r < R; ++r)
    for (int t = 0; t < T; ++t) mad += std::abs(zeta[r][t] - forecast[t]) / (R * T);
  auto level = [&](double dev) { return dev > mad / 2 ? 0 : dev < -mad / 2 ? 2 : 1; };  // (+m, 0, −m)
  std::vector<std::vector<long>> counts(3, std::vector<long>(3, 0));
  for (int r = 0; r < R; ++r)
    for (int t = 0; t + 1 < T; ++t) ++counts[level(zeta[r][t] - forecast[t])][level(zeta[r][t + 1] - forecast[t + 1])];

  const TimeSeries s = read_time_series(file, {"measured_on", "ac_power_2"});
  AggregationOptions a;
  a.from = parse_date("2012-01-01", "from");
  a.to = parse_date("2012-06-30", "to");
  const ChainEstimate e = estimate_chain(aggregate_replicates(s, a), ChainEstimationOptions{});
  for (int t = 0; t < T; ++t) EXPECT_NEAR(e.forecast[t], forecast[t], 1e-9) << t;
  EXPECT_NEAR(e.mean_absolute_deviation, mad, 1e-9);
  EXPECT_NEAR(e.levels[0], mad, 1e-9);
  EXPECT_EQ(e.counts[0], counts);
  for (int i = 0; i < 3; ++i) {
    long total = 0;
    for (long c : counts[i]) total += c;
    double row = 0;
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(e.transition[0][i][j], static_cast<double>(counts[i][j]) / total, 1e-15);
      row += e.transition[0][i][j];
    }
    EXPECT_NEAR(row, 1, 1e-12);
  }
  // The estimate is a valid renewable chain.
  const RenewableChain chain = to_renewable_chain(e);
  EXPECT_EQ(chain.stages(), 7);
}

}  // namespace
}  // namespace smg
