#include "smg/app/option_table.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "smg/app/field_names.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/price.hpp"
#include "smg/app/report.hpp"
#include "smg/app/solve.hpp"

namespace smg::app {
namespace {

struct Toy {
  std::int64_t count = 3;
  double rate = 0.5;
  std::string mode = "fast";
  std::optional<std::uint64_t> seed;
};

OptionTable<Toy> toy_table() {
  OptionTable<Toy> t;
  t.add("count", SMG_OPTION(count), "How many", NumberRule::at_least(1).meaning("that many").or_value(-1, "automatic"))
      .add("rate", SMG_OPTION(rate), "A rate", NumberRule::in(0, 1, true, false).because("a probability"))
      .add("mode", SMG_OPTION(mode), "A mode", {}, {{"fast", "quick"}, {"exact", ""}})
      .add("seed", SMG_OPTION(seed), "A seed", {}, {}, "the scenario's");
  return t;
}

Toy with_count(std::int64_t v) {
  Toy s;
  s.count = v;
  return s;
}
Toy with_rate(double v) {
  Toy s;
  s.rate = v;
  return s;
}
Toy with_mode(std::string v) {
  Toy s;
  s.mode = std::move(v);
  return s;
}

std::string refusal(const OptionTable<Toy>& t, const Toy& s) {
  try {
    t.validate(s);
  } catch (const SettingsError& e) {
    return e.what();
  }
  return "";
}

TEST(OptionTable, ChecksBoundsSpecialValuesAndChoicesWithTheirMessages) {
  const OptionTable<Toy> t = toy_table();
  EXPECT_EQ(refusal(t, Toy{}), "");
  EXPECT_EQ(refusal(t, with_count(-1)), "");
  EXPECT_EQ(refusal(t, with_count(0)), "count: value 0 is not allowed, must be ≥ 1 (that many) or -1 (automatic)");
  EXPECT_EQ(refusal(t, with_rate(0)), "rate: value 0 is not allowed, must be in (0, 1]; a probability");
  EXPECT_EQ(refusal(t, with_rate(1)), "");
  EXPECT_EQ(refusal(t, with_rate(std::nan(""))), "rate: value nan is not allowed, must be in (0, 1]; a probability");
  EXPECT_EQ(refusal(t, with_mode("slow")), "mode: \"slow\" is not known, must be fast or exact");
}

TEST(OptionTable, DefaultsComeFromTheSettingsStruct) {
  const OptionTable<Toy> t = toy_table();
  EXPECT_EQ(OptionTable<Toy>::default_text(*t.find("count")), "3");
  EXPECT_EQ(OptionTable<Toy>::default_text(*t.find("rate")), "0.5");
  EXPECT_EQ(OptionTable<Toy>::default_text(*t.find("mode")), "fast");
  EXPECT_EQ(OptionTable<Toy>::default_text(*t.find("seed")), "the scenario's");
  EXPECT_EQ(OptionTable<Toy>::allowed_text(*t.find("mode")), "fast or exact");
}

// A nested table reads its defaults from the outer struct: price's FP cap is price's (20000),
// learn's is learn's (1000); both tables check the same bounds.
TEST(OptionTable, ANestedTableKeepsTheOuterDefaults) {
  const auto& learn = learn_options();
  const auto& price = price_options();
  ASSERT_NE(learn.find("iterations"), nullptr);
  ASSERT_NE(price.find("iterations"), nullptr);
  EXPECT_EQ(OptionTable<LearnSettings>::default_text(*learn.find("iterations")),
            std::to_string(LearnSettings{}.iterations));
  EXPECT_EQ(OptionTable<PriceSettings>::default_text(*price.find("iterations")),
            std::to_string(PriceSettings{}.learn.iterations));
  EXPECT_NE(LearnSettings{}.iterations, PriceSettings{}.learn.iterations);
  EXPECT_EQ(price.find("seed")->description,
            lower_level_options().find("seed")->description);  // one seed: the lower level's
  PriceSettings p;
  p.learn.iterations = 0;
  try {
    p.validate();
    FAIL() << "iterations 0 accepted";
  } catch (const SettingsError& e) {
    EXPECT_EQ(std::string(e.what()), "iterations: value 0 is not allowed, must be ≥ 1");
  }
}

// Every settings field a table declares is one the job's validate() reaches: a value outside
// the table's bounds is refused by validate() with the field's name.
TEST(OptionTable, EveryJobsValidateUsesItsTable) {
  LearnSettings l;
  l.policy_step_exponent = 0.5;
  EXPECT_THROW(l.validate(), SettingsError);
  ReportSettings r;
  r.learn_iterations = 0;
  try {
    r.validate();
    FAIL();
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "learn_iterations");
  }
  LowerLevelSettings s;
  s.solver = "simplex";
  try {
    s.validate();
    FAIL();
  } catch (const SettingsError& e) {
    EXPECT_EQ(std::string(e.what()), "solver: \"simplex\" is not known, must be potential or fip");
  }
}

/// docs/options.md between its markers.
std::string documented_tables(std::string& whole) {
  std::ifstream in(std::string(SMG_SOURCE_DIR) + "/docs/options.md");
  std::stringstream s;
  s << in.rdbuf();
  whole = s.str();
  const std::string begin = "<!-- generated from the option tables: begin -->\n";
  const std::string end = "<!-- generated from the option tables: end -->";
  const auto b = whole.find(begin), e = whole.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return "(markers missing)";
  return whole.substr(b + begin.size(), e - b - begin.size());
}

// The docs list every option of every table with its real default, and nothing else. When it
// fails, the tables as they are now are in build/docs-options.md: copy them between the markers.
TEST(OptionTable, DocsListEveryOptionWithItsDefaultAndNothingElse) {
  std::string whole;
  const std::string documented = documented_tables(whole);
  const std::string generated = options_markdown();
  if (documented != generated) {
    std::ofstream(std::string(SMG_BUILD_DIR) + "/docs-options.md") << generated;
    FAIL() << "docs/options.md does not match the option tables; the tables are in " << SMG_BUILD_DIR
           << "/docs-options.md";
  }
}

}  // namespace
}  // namespace smg::app
