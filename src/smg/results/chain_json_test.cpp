// `smg chain estimate`'s JSON and table: streamed, the JSON is the bytes of the document built in
// memory (nlohmann's dump(2)); neither the JSON nor the table grows the heap with the stages and
// levels (glibc's mallinfo2; the sanitizer build, whose allocator glibc does not see, skips it).
#include "smg/results/chain_json.hpp"

#include <gtest/gtest.h>

#include <sstream>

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
#endif

}  // namespace
}  // namespace smg
