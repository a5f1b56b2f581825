// price.json's grid in memory: the pricing search's memory estimate (leader/pricing_search.hpp,
// kGridPointOutputBytes) covers what each grid point takes in the document, its text and
// the table, measured on the heap (glibc's mallinfo2).
#include "smg/results/solution_json.hpp"

#include <gtest/gtest.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/results/solution_table.hpp"

// glibc's counters see only glibc's heap: under AddressSanitizer (whose allocator replaces it)
// they stay still, so the measurement is made by the Release build's suite, not the sanitizer's.
#if defined(__SANITIZE_ADDRESS__)
#define SMG_GLIBC_HEAP 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SMG_GLIBC_HEAP 0
#endif
#endif
#if !defined(SMG_GLIBC_HEAP) && defined(__GLIBC__)
#define SMG_GLIBC_HEAP 1
#endif

namespace smg {
namespace {

#if SMG_GLIBC_HEAP
std::size_t heap_in_use() { return mallinfo2().uordblks; }

TEST(PricingDocument, EachGridPointTakesNoMoreThanTheSearchEstimates) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  constexpr std::size_t kAlphas = 200, kBetas = 100, kPoints = kAlphas * kBetas;
  PricingSearchResult result;
  result.solver = "potential";
  for (std::size_t a = 0; a < kAlphas; ++a)
    for (std::size_t b = 0; b < kBetas; ++b)  // numbers of 17 digits, as most computed ones are
      result.grid.push_back({10 + 0.123456789012345 * a, 20 + 0.987654321098765 * b, 356.04442612345678 + a * b,
                             1e-300 * (a + b + 1), true});
  // The document in memory, then its text (dump grows a string by doubling, and price.json is
  // written from dump(2) + "\n": up to three texts at once) and the table (grown by doubling).
  const std::size_t before = heap_in_use();
  double document = 0, text = 0, table = 0;
  {
    const Json doc = pricing_json(scenario, result, Json::object());
    document = static_cast<double>(heap_in_use() - before) / kPoints;
    text = static_cast<double>((doc.dump(2) + "\n").size()) / kPoints;
    table = static_cast<double>(pricing_table(scenario, result).size()) / kPoints;
  }
  EXPECT_GT(text, 60);  // the document and the table hold every point
  EXPECT_GT(table, 14);
  const double per_point = document + 3 * text + 2 * table;
  EXPECT_LE(per_point, static_cast<double>(kGridPointOutputBytes))
      << document << " + 3 × " << text << " + 2 × " << table << " bytes per grid point";
  EXPECT_GE(per_point, 0.8 * static_cast<double>(kGridPointOutputBytes))
      << document << " + 3 × " << text << " + 2 × " << table << ": the estimate is too high";
}
#endif

}  // namespace
}  // namespace smg
