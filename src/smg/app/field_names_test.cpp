#include "smg/app/field_names.hpp"

#include <gtest/gtest.h>

#include "smg/app/learn.hpp"

namespace smg::app {
namespace {

TEST(FieldNames, OneFieldIsAFlagOnTheCommandLineAndAKeywordInPython) {
  EXPECT_EQ(field_name("max_iterations", FieldStyle::Flag), "--max-iterations");
  EXPECT_EQ(field_name("max_iterations", FieldStyle::Keyword), "max_iterations=");
  EXPECT_EQ(field_name("levels[1]", FieldStyle::Flag), "--levels");
  EXPECT_EQ(field_name("theta_omega", FieldStyle::Flag), "--theta-stage");  // one flag, two fields
}

TEST(FieldNames, PythonReservedWordsTakeATrailingUnderscoreAsKeywords) {
  EXPECT_EQ(field_name("from", FieldStyle::Keyword), "from_=");
  EXPECT_EQ(field_name("from", FieldStyle::Flag), "--from");
  EXPECT_EQ(field_name("to", FieldStyle::Keyword), "to=");
  EXPECT_EQ(render_fields("`from` is after `to`", FieldStyle::Keyword), "from_ is after to");
}

TEST(FieldNames, MentionsOfOtherFieldsAreRenderedInTheSameStyle) {
  const std::string m = "give `smoothing` λ, or `empty_rows=stay`; `not a field` stays";
  EXPECT_EQ(render_fields(m, FieldStyle::Flag), "give --smoothing λ, or --empty-rows stay; `not a field` stays");
  EXPECT_EQ(render_fields(m, FieldStyle::Keyword), "give smoothing λ, or empty_rows=\"stay\"; `not a field` stays");
}

TEST(FieldNames, SettingsErrorsNameTheirField) {
  LearnSettings s;
  s.iterations = 0;
  try {
    s.validate();
    FAIL() << "iterations = 0 was accepted";
  } catch (const SettingsError& e) {
    EXPECT_EQ(describe(e, FieldStyle::Flag), "--iterations: value 0 is not allowed, must be ≥ 1");
    EXPECT_EQ(describe(e, FieldStyle::Keyword), "iterations=: value 0 is not allowed, must be ≥ 1");
  }
  s = {};
  s.policy_step_exponent = 0.5;
  EXPECT_THROW(s.validate(), SettingsError);
  s = {};
  s.variant = "greedy";
  EXPECT_THROW(s.validate(), SettingsError);
}

}  // namespace
}  // namespace smg::app
