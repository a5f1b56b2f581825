#include "smg/app/field_names.hpp"

#include <gtest/gtest.h>

namespace smg::app {
namespace {

TEST(FieldNames, FlagsAreDashedAndKeywordsAreAssignments) {
  EXPECT_EQ(field_name("max_iterations", FieldStyle::Flag), "--max-iterations");
  EXPECT_EQ(field_name("max_iterations", FieldStyle::Keyword), "max_iterations=");
  EXPECT_EQ(field_name("levels[1]", FieldStyle::Flag), "--levels");  // an element names its field
  EXPECT_EQ(field_name("theta_omega", FieldStyle::Flag), "--theta-stage");
}

TEST(FieldNames, PythonReservedWordsTakeATrailingUnderscore) {
  EXPECT_EQ(field_name("from", FieldStyle::Keyword), "from_=");
  EXPECT_EQ(field_name("from", FieldStyle::Flag), "--from");
  EXPECT_EQ(field_name("to", FieldStyle::Keyword), "to=");
  EXPECT_EQ(render_fields("`from` is after `to`", FieldStyle::Keyword), "from_ is after to");
}

TEST(FieldNames, MentionsAreRenderedInTheFrontEndsStyle) {
  const std::string message = "the path tree is too large; use `nashconv=markov` or raise `node_limit`";
  EXPECT_EQ(render_fields(message, FieldStyle::Flag),
            "the path tree is too large; use --nashconv markov or raise --node-limit");
  EXPECT_EQ(render_fields(message, FieldStyle::Keyword),
            "the path tree is too large; use nashconv=\"markov\" or raise node_limit");
  EXPECT_EQ(render_fields("`not a field!` stays", FieldStyle::Keyword), "`not a field!` stays");
}

TEST(FieldNames, DescribeNamesTheSettingsField) {
  const SettingsError e("iterations", "value 0 is not allowed, must be ≥ 1");
  EXPECT_EQ(describe(e, FieldStyle::Flag), "--iterations: value 0 is not allowed, must be ≥ 1");
  EXPECT_EQ(describe(e, FieldStyle::Keyword), "iterations=: value 0 is not allowed, must be ≥ 1");
  EXPECT_EQ(describe(Error("a.toml:3: pricing.alpha: must be > 0"), FieldStyle::Keyword),
            "a.toml:3: pricing.alpha: must be > 0");
}

}  // namespace
}  // namespace smg::app
