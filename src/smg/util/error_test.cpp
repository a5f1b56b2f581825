#include "smg/util/error.hpp"

#include <gtest/gtest.h>

namespace smg {
namespace {

TEST(Error, ChecksThrowTheInternalErrorTypeWithBothValues) {
  try {
    const int have = 3, want = 4;
    SMG_CHECK_EQ(have, want);
    FAIL() << "SMG_CHECK_EQ did not throw";
  } catch (const InternalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("check `have == want` failed: 3 vs 4"), std::string::npos) << m;
    EXPECT_NE(m.find("error_test.cpp"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(SMG_CHECK_LE(2, 2));
  EXPECT_THROW(SMG_CHECK_LT(2, 2), InternalError);
  EXPECT_THROW(SMG_CHECK(1 > 2, "one is not above two"), InternalError);
}

TEST(Error, BadInputSettingsAndBugsAreDifferentTypes) {
  // A caller can tell them apart: bad input (Error), a bad job setting (SettingsError), a bug.
  EXPECT_THROW(throw Error("users[0].theta", "must be > 0"), Error);
  try {
    throw SettingsError("iterations", "value 0 is not allowed");
  } catch (const InternalError&) {
    FAIL() << "a SettingsError is not an InternalError";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "iterations");
    EXPECT_EQ(e.detail(), "value 0 is not allowed");
  }
}

}  // namespace
}  // namespace smg
