// `smg chain estimate`'s JSON, TOML and table: streamed, the JSON is the bytes of the document
// built in memory (nlohmann's dump(2)), the TOML those of the table toml++ printed; none grows the
// heap with the stages and levels (glibc's mallinfo2; the sanitizer build, whose allocator glibc
// does not see, skips it).
#include "smg/results/chain_json.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "heap_watch.hpp"

namespace smg {
namespace {

using Json = nlohmann::ordered_json;

/// A hand-made estimate of `replicates` × `stages` with `levels` levels, one transition matrix
/// per step (per_stage) or pooled, numbers of 17 digits (no estimation: the writers only read it).
struct SyntheticChain {
  TimeSeries series;
  ReplicateMatrix zeta;
  ChainEstimate estimate;

  SyntheticChain(int replicates, int stages, int levels, bool per_stage) {
    series.source = "pv.csv";
    series.values.assign(10, 1.0);
    series.blanks = 1;
    zeta.from = "2012-01-01";
    zeta.to = "2012-12-31";
    zeta.step_minutes = 15;
    zeta.skipped.push_back({"2012-02", "has 0 of 96 values"});
    ChainEstimate& e = estimate;
    e.per_stage = per_stage;
    e.smoothing = 0.5;
    for (int l = 0; l < levels; ++l) e.levels.push_back(-3.3333333333333335 + 0.70710678118654757 * l);
    for (int t = 0; t < stages; ++t) {
      zeta.stage_labels.push_back("day " + std::to_string(t + 1));
      e.forecast.push_back(12.345678901234567 + t);
    }
    for (int r = 0; r < replicates; ++r) {
      zeta.replicate_labels.push_back("2012-" + std::to_string(r + 1));
      zeta.values.emplace_back();
      e.level_index.emplace_back();
      for (int t = 0; t < stages; ++t) {
        zeta.values.back().push_back(0.1234567890123456 * (r + t));
        e.level_index.back().push_back((r + t) % levels);
      }
    }
    const int matrices = per_stage ? stages - 1 : 1;
    for (int k = 0; k < matrices; ++k) {
      e.counts.emplace_back(levels, std::vector<long>(levels));
      e.transition.emplace_back(levels, std::vector<double>(levels));
      for (int a = 0; a < levels; ++a)
        for (int b = 0; b < levels; ++b) {
          e.counts[k][a][b] = (k + a * b) % 7;
          e.transition[k][a][b] = 0.012345678901234567 * ((k + a + b) % 9);
        }
    }
    e.filled_rows.push_back({0, 1});
    e.initial_counts.assign(levels, 2);
    e.initial.assign(levels, 1.0 / levels);
  }
  ChainEstimationReport report() const { return {series, zeta, estimate}; }
};

std::string streamed_json(const ChainEstimationReport& report, const Json& metadata) {
  std::ostringstream out;
  write_chain_json(out, report, metadata);
  return std::move(out).str();
}

TEST(ChainDocument, TheStreamedTextIsTheDumpOfTheDocument) {
  const Json metadata{{"smg_version", "x"}, {"options", {{"levels", nullptr}}}};
  for (const bool per_stage : {false, true}) {
    const SyntheticChain chain(3, 5, 3, per_stage);
    const Json doc = chain_json(chain.report(), metadata);
    EXPECT_EQ(streamed_json(chain.report(), metadata), doc.dump(2)) << "per_stage " << per_stage;
    // The shape docs/renewable-chain.md gives: one 3 × 3 matrix, or one per step (4 steps).
    EXPECT_EQ(doc["counts"].size(), per_stage ? 4u : 3u);
    EXPECT_EQ(doc["transition"].size(), per_stage ? 4u : 3u);
    EXPECT_EQ(doc["transition"][0][0].is_array(), per_stage);
    EXPECT_EQ(per_stage ? doc["counts"][3] : doc["counts"],
              Json::parse(per_stage ? "[[3,3,3],[3,4,5],[3,5,0]]" : "[[0,0,0],[0,1,2],[0,2,4]]"));
    EXPECT_EQ(doc["replicates"][2]["levels"][1], chain.estimate.levels[0]);  // (2 + 1) % 3
    EXPECT_EQ(doc["filled_rows"][0]["step"], per_stage ? "1 -> 2" : "pooled");
  }
}

/// The TOML as `smg chain estimate --format toml` wrote it before it was streamed: the whole
/// [renewables] table built as a toml++ document, then printed (kept here as the reference).
std::string toml_built_whole(const ChainEstimationReport& report) {
  const ReplicateMatrix& z = report.zeta;
  const ChainEstimate& e = report.estimate;
  const std::size_t L = e.levels.size();
  const double lambda = e.smoothing.value_or(0.0);
  const auto fraction = [&](std::size_t k, std::size_t from, std::size_t to) {
    double total = 0;
    for (long c : e.counts[k][from]) total += static_cast<double>(c);
    if (total + L * lambda == 0) return std::string(from == to ? "1/1" : "0/1");
    return fmt::format("{:.12g}/{:.12g}", static_cast<double>(e.counts[k][from][to]) + lambda, total + L * lambda);
  };
  toml::array forecast, levels, initial;
  for (double f : e.forecast) forecast.push_back(f);
  for (double l : e.levels) levels.push_back(l);
  double initial_total = 0;
  for (long c : e.initial_counts) initial_total += static_cast<double>(c);
  for (std::size_t l = 0; l < L; ++l)
    initial.push_back(e.empirical_initial ? fmt::format("{:.12g}/{:.12g}", e.initial_counts[l] + lambda,
                                                        initial_total + static_cast<double>(L) * lambda)
                                          : fmt::format("1/{}", L));
  auto matrix = [&](std::size_t k) {
    toml::array rows;
    for (std::size_t a = 0; a < L; ++a) {
      toml::array row;
      for (std::size_t b = 0; b < L; ++b) row.push_back(fraction(k, a, b));
      rows.push_back(std::move(row));
    }
    return rows;
  };
  toml::array transition;
  if (e.per_stage)
    for (std::size_t k = 0; k < e.counts.size(); ++k) transition.push_back(matrix(k));
  else
    transition = matrix(0);
  toml::table renewables{{"forecast", std::move(forecast)},
                         {"levels", std::move(levels)},
                         {"transition", std::move(transition)},
                         {"initial", std::move(initial)}};
  toml::table root{{"renewables", std::move(renewables)}};
  std::ostringstream out;
  out << fmt::format("# Estimated by smg chain estimate from {} ({} layout, {}..{}, scale {:g}):\n",
                     report.series.source, layout_name(z.layout), z.from, z.to, z.scale);
  out << fmt::format("# {} replicates x {} stages, {} skipped; levels {}; {} transition matrix{}{}.\n", z.replicates(),
                     z.stages(), z.skipped.size(),
                     e.auto_levels ? fmt::format("{} automatic, spaced by the mean absolute deviation {:.6g}",
                                                 e.levels.size(), e.mean_absolute_deviation)
                                   : std::string("given"),
                     e.per_stage ? "one" : "one pooled", e.per_stage ? " per step" : "",
                     e.smoothing ? fmt::format(", add-{:g} smoothing", *e.smoothing) : ", no smoothing");
  if (!e.filled_rows.empty())
    out << fmt::format("# {} rows without observations set to stay at their level (probability 0 to be there).\n",
                       e.filled_rows.size());
  if (e.empirical_initial) out << "# initial: the levels' frequencies at stage 1.\n";
  out << "# Transition rows and columns follow the order of levels.\n";
  out << root << '\n';
  return out.str();
}

// The streamed TOML is, byte for byte, the document toml++ printed: every array inline or one
// element a line as toml++ lays it out (short and long rows, at each depth of nesting, an empty
// list of steps), pooled or per step, with and without smoothing, uniform or empirical initial.
TEST(ChainToml, TheStreamedTextIsTheDocumentTomlPlusPlusPrinted) {
  int cases = 0;
  for (const bool per_stage : {false, true})
    for (const int levels : {1, 2, 3, 5, 9, 14})
      for (const int stages : {1, 2, 6})
        for (const int smoothing : {0, 1, 2})
          for (const bool empirical : {false, true}) {
            SyntheticChain chain(3, stages, levels, per_stage);
            ChainEstimate& e = chain.estimate;
            e.smoothing = smoothing == 0 ? std::nullopt : std::optional<double>(smoothing == 1 ? 0.5 : 1.0 / 3);
            e.empirical_initial = empirical;
            e.auto_levels = levels % 2 == 1;
            for (int a = 0; a < levels && !e.counts.empty(); ++a) e.counts[0][a][0] += 123456789L * a;
            if (levels > 2 && !e.counts.empty()) e.counts[0][2].assign(levels, 0);  // an empty row
            e.forecast.push_back(0.5);  // the float arrays' widths: toml++'s own (|x| ≥ 0.1: below,
            e.levels[0] = -0.123;       // toml++'s count is undefined, see the check after the loop)
            EXPECT_EQ(chain_toml(chain.report()), toml_built_whole(chain.report()))
                << "per_stage " << per_stage << ", " << levels << " levels, " << stages << " stages, smoothing "
                << smoothing << ", empirical " << empirical;
            ++cases;
          }
  EXPECT_EQ(cases, 216);
  // Both layouts of a row and of a matrix occur (else the comparison above tests one of them).
  SyntheticChain narrow(3, 2, 2, false), wide(3, 6, 14, true);
  wide.estimate.smoothing = 1.0 / 3;
  EXPECT_NE(chain_toml(narrow.report()).find("transition = [ [ '"), std::string::npos);
  EXPECT_NE(chain_toml(wide.report()).find("transition = [\n    [\n        [\n            '"), std::string::npos);
  const toml::table parsed = toml::parse(chain_toml(wide.report()));
  EXPECT_EQ(parsed["renewables"]["transition"].as_array()->size(), 5u);
  // Values below 0.1, where toml++'s own width count is undefined (it casts a negative log10 to
  // an unsigned number): written all the same, and read back as they were.
  SyntheticChain small(3, 2, 3, false);
  small.estimate.forecast.push_back(1e-7);
  small.estimate.levels[0] = -0.0123;
  const toml::table back = toml::parse(chain_toml(small.report()));
  const toml::array& forecast = *back["renewables"]["forecast"].as_array();
  ASSERT_EQ(forecast.size(), small.estimate.forecast.size());
  EXPECT_EQ(forecast.back().value<double>(), 1e-7);
  EXPECT_EQ((*back["renewables"]["levels"].as_array())[0].value<double>(), -0.0123);
}

#if SMG_GLIBC_HEAP
using testing::HeapWatch;

// 3,000 stages × 8 levels, a matrix per step: about 11 MB of JSON (every number on its line),
// several times that as a Json in memory. The streamed writer's heap does not grow with it.
TEST(ChainDocument, ManyStagesAndLevelsAreStreamedWithoutBuildingThemInMemory) {
  const SyntheticChain chain(12, 3000, 8, true);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_chain_json(out, chain.report(), Json::object());
  }
  EXPECT_GT(streamed.written(), std::size_t{8} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << chain_json(chain.report(), Json::object()).dump(2);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}

// The table: a row per stage and per level of each step's matrix, written row by row.
TEST(ChainTable, ManyStagesAndLevelsAreWrittenRowByRow) {
  const SyntheticChain chain(12, 3000, 8, true);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_chain_table(out, chain.report());
  }
  EXPECT_GT(streamed.written(), std::size_t{3} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << chain_table(chain.report());
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}

// The TOML: 3,000 stages × 8 levels, a matrix per step (about 2.3 MB of fractions), written row by
// row; the document toml++ built whole grew the heap by more than it wrote.
TEST(ChainToml, ManyStagesAndLevelsAreWrittenRowByRow) {
  const SyntheticChain chain(12, 3000, 8, true);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_chain_toml(out, chain.report());
  }
  EXPECT_GT(streamed.written(), std::size_t{2} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << toml_built_whole(chain.report());
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}
#endif

}  // namespace
}  // namespace smg
