// The result documents of `smg solve` and `smg price`: streamed, they are the bytes of the
// document built in memory (nlohmann's dump(2)), and the heap does not grow with their stages
// or grid points (glibc's mallinfo2); nor does it while their tables on stdout are written, so
// the pricing search's memory estimate (leader/pricing_search.cpp) counts only the points.
#include "smg/results/solution_json.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "cli_runner.hpp"
#include "heap_watch.hpp"
#include "smg/app/price.hpp"
#include "smg/app/solve.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/results/price_files.hpp"
#include "smg/results/solution_table.hpp"

namespace smg {
namespace {

std::string streamed_solution(const Scenario& scenario, const DemandGameSolution& solution, bool per_user,
                              const Json& metadata) {
  std::ostringstream out;
  write_solution_json(out, scenario, solution, per_user, metadata);
  return out.str();
}

std::string streamed_price(const Scenario& scenario, const app::PriceResult& result, const Json& metadata) {
  std::ostringstream out;
  write_price_json(out, scenario, result, metadata);
  return out.str();
}

// FIP's solution carries every optional part: profiles (demands, values), the FIP trace, the
// stage games' potentials and NE gaps; the potential maximiser's, totals and certificates.
TEST(SolutionDocument, TheStreamedTextIsTheDumpOfTheDocument) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  for (const std::string solver : {"fip", "potential"}) {
    app::SolveSettings settings;
    settings.lower.solver = solver;
    const app::SolveResult r = app::solve(scenario, settings);
    const Json metadata{{"note", "a \"quoted\" line\nand another"}, {"list", {1, 2.5, nullptr}}};
    for (const bool per_user : {false, true}) {
      const Json doc = solution_json(scenario, r.solution, per_user, metadata);
      EXPECT_EQ(streamed_solution(scenario, r.solution, per_user, metadata), doc.dump(2)) << solver << per_user;
      EXPECT_EQ(doc["stages"].size(), 7u * 3u);
      EXPECT_EQ(doc.contains("values"), per_user) << solver;
      EXPECT_EQ(doc["stages"][0].contains("demands"), per_user) << solver;
      EXPECT_EQ(doc.contains("fip"), solver == "fip");
    }
  }
}

// The grid search's document alone and with every block that comes before its grid (the
// comparison, the constraints, the refinement), and the exact search's.
TEST(PriceDocument, TheStreamedTextIsTheDumpOfTheDocument) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  app::PriceSettings plain;
  plain.alpha = {18.0, 20.0, 22.0};
  plain.beta = {19.0, 21.0};
  app::PriceSettings blocks = plain;
  blocks.refine = "nelder-mead";
  blocks.refine_max_evaluations = 12;
  blocks.constraints.price_cap = 1e6;
  blocks.compare = true;
  app::PriceSettings exact = plain;
  exact.search = "exact";
  for (const app::PriceSettings& settings : {plain, blocks, exact}) {
    const app::PriceResult r = app::price(scenario, settings);
    const Json doc = price_json(scenario, r, Json{{"m", 1}});
    EXPECT_EQ(streamed_price(scenario, r, Json{{"m", 1}}), doc.dump(2));
    EXPECT_EQ(doc.contains("grid"), !r.exact);
    EXPECT_EQ(doc.contains("refinement"), r.refinement.has_value());
    EXPECT_EQ(doc.contains("comparison"), !r.comparison.empty());
  }
}

#if SMG_GLIBC_HEAP
using testing::HeapWatch;

/// A grid search's result of `alphas` × `betas` points with numbers of 17 digits, as most
/// computed ones are (no lower-level solve: the documents only read the points).
PricingSearchResult synthetic_grid(std::size_t alphas, std::size_t betas) {
  PricingSearchResult result;
  result.solver = "potential";
  for (std::size_t a = 0; a < alphas; ++a)
    for (std::size_t b = 0; b < betas; ++b)
      result.grid.push_back({10 + 0.123456789012345 * a, 20 + 0.987654321098765 * b, 356.04442612345678 + a * b,
                             1e-300 * (a + b + 1), true});
  return result;
}

/// A solution of `stages` × `levels` stage games with numbers of 17 digits (no solve: the
/// documents only read the outcomes).
DemandGameSolution many_stages(int stages, int levels) {
  DemandGameSolution solution;
  solution.solver = "potential";
  solution.selection = "the potential's maximiser";
  solution.users = 50;
  solution.stages = stages;
  solution.levels = levels;
  solution.ne_gap = 1e-12;
  for (int t = 0; t < solution.stages; ++t)
    for (int l = 0; l < solution.levels; ++l)
      solution.outcomes.push_back({t, l, 20.0 * (1 - l), 70.123456789012345 + l, 0.33333333333333331, 1.0, 2.0,
                                   97.123456789012345 + t, 3.1234567890123456 * t, 27.000000000000004, -1234.5678901234567,
                                   1e-13 * t});
  return solution;
}

// summary.json of 20,000 stages × 3 levels: about 16 MB of JSON, several times that as a Json in
// memory. The streamed writer's heap does not grow with it; the in-memory build's does.
TEST(SolutionDocument, ManyStagesAreStreamedWithoutBuildingThemInMemory) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  const DemandGameSolution solution = many_stages(20000, 3);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_solution_json(out, scenario, solution, true, Json::object());
  }
  EXPECT_GT(streamed.written(), std::size_t{12} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << solution_json(scenario, solution, true, Json::object()).dump(2);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}

// price.json of a 400 × 250 grid: about 15 MB of JSON. Streamed, the heap does not grow with it.
TEST(PriceDocument, ALargeGridIsStreamedWithoutBuildingItInMemory) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  app::PriceResult result;
  result.search = synthetic_grid(400, 250);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_price_json(out, scenario, result, Json::object());
  }
  EXPECT_GT(streamed.written(), std::size_t{12} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << price_json(scenario, result, Json::object()).dump(2);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}

// What a grid point takes once the search is done: nothing. price.json and the table on stdout
// are written point by point, so the search's estimate (leader/pricing_search.cpp) counts only
// the PricingGridPoint itself. Measured on 100,000 points: the heap grows by less than 2.5
// bytes a point (a constant 64 KiB or so) while both outputs hold every point; the table built
// whole took 15 to 30.
TEST(PricingDocument, EachGridPointTakesNoMoreThanTheSearchEstimates) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  constexpr std::size_t kPoints = 1000 * 100;
  app::PriceResult result;
  result.search = synthetic_grid(1000, 100);
  HeapWatch document, table;
  {
    std::ostream out(&document);
    write_price_json(out, scenario, result, Json::object());
  }
  {
    std::ostream out(&table);
    write_price_table(out, scenario, result);
  }
  EXPECT_GT(document.written(), 60 * kPoints);  // the document and the table hold every point
  EXPECT_GT(table.written(), 14 * kPoints);
  EXPECT_LT(document.growth() + table.growth(), 5 * kPoints / 2)
      << document.growth() << " + " << table.growth() << " bytes for " << kPoints << " grid points";
}

// The table on stdout of a 1000 × 1000 grid (the 7000 × 1000 prints 7·10^6 cells):
// about 15 MB, written row by row; the string form's heap holds it all.
TEST(PriceTable, ALargeGridIsWrittenRowByRow) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  app::PriceResult result;
  result.search = synthetic_grid(1000, 1000);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_price_table(out, scenario, result);
  }
  EXPECT_GT(streamed.written(), std::size_t{14} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << price_table(scenario, result);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}

// smg solve's table of 60,000 stage games: a row each (about 6 MB), written row by row.
TEST(SolutionTable, ManyStagesAreWrittenRowByRow) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  const DemandGameSolution solution = many_stages(20000, 3);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_solution_table(out, scenario, solution);
  }
  EXPECT_GT(streamed.written(), std::size_t{5} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << solution_table(scenario, solution);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}
#endif

}  // namespace
}  // namespace smg
