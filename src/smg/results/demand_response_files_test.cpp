// indicators.json: streamed tariff by tariff and bill by bill, the bytes of the document built
// in memory (nlohmann's dump(2)); its heap does not grow with the bills (one per class or group).
#include "smg/results/demand_response_files.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cli_runner.hpp"
#include "heap_watch.hpp"

namespace smg {
namespace {

/// A tariff's indicators with `bills` group bills and numbers of 17 digits (no solve).
app::TariffIndicators tariff_with_bills(std::size_t bills, bool optimum) {
  app::TariffIndicators t{"rtp_best", "the leader's best real-time price", {}};
  DemandResponseIndicators& r = t.indicators;
  r.peak_demand = 123.45678901234567;
  r.peak_stage = 3;
  r.average_demand = 98.765432109876543;
  r.peak_to_average = 1.2499999999999998;
  r.energy = 2370.3703703703704;
  r.revenue = 45678.901234567891;
  r.leader_payoff = -1234.5678901234567;
  for (std::size_t g = 0; g < bills; ++g)
    r.bills.push_back({"users[" + std::to_string(g) + "]", static_cast<std::int64_t>(g % 5), 12.345678901234567 * g});
  if (optimum)
    t.optimum = app::TariffOptimum{400.5,
                                   false,
                                   "ties go to the lower price",
                                   {{1, 12, 0.25}, {13, 24, 0.5}},
                                   {0.25, 0.49999999999999994},
                                   {200.25, 200.25},
                                   1.5};
  return t;
}

TEST(IndicatorsDocument, TheStreamedTextIsTheDumpOfTheDocument) {
  const std::vector<app::TariffIndicators> tariffs{tariff_with_bills(3, false), tariff_with_bills(2, true)};
  for (const app::TariffIndicators& t : tariffs) {
    std::ostringstream out;
    {
      JsonWriter sink(out, 2);
      write_indicators(sink, t);
    }
    EXPECT_EQ(out.str(), indicators_json(t).dump(2));
  }
  // The file: metadata, the flat price and how it was set, the tariffs (docs/output-format.md).
  testing::TempDir dir;
  app::DemandResponse response;
  response.flat_price = 0.3;
  const Json metadata{{"smg_version", "x"}};
  write_demand_response_files(dir.path(), tariffs, &response, metadata);
  std::ifstream in(dir.path() / "indicators.json", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Json expected{{"metadata", metadata}, {"flat_price", {{"value", 0.3}, {"rule", "revenue-neutral"}}}};
  expected["tariffs"] = Json::array({indicators_json(tariffs[0]), indicators_json(tariffs[1])});
  EXPECT_EQ(text, expected.dump(2) + "\n");
  EXPECT_EQ(indicators_json(tariffs[1])["bills"][1]["group"], "users[1]");
  EXPECT_EQ(indicators_json(tariffs[1])["optimum"]["blocks"][1]["last_stage"], 24);
}

#if SMG_GLIBC_HEAP
using testing::HeapWatch;

// A tariff with 100,000 bills (one per class of a large population): about 13 MB of JSON.
// Streamed, the heap does not grow with it; built in memory, it does.
TEST(IndicatorsDocument, ManyBillsAreStreamedWithoutBuildingThemInMemory) {
  const app::TariffIndicators t = tariff_with_bills(100000, true);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    JsonWriter sink(out, 2);
    write_indicators(sink, t);
  }
  EXPECT_GT(streamed.written(), std::size_t{10} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << indicators_json(t).dump(2);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}
#endif

}  // namespace
}  // namespace smg
