// FieldCheck: the first broken rule of an options struct, named by its field; members' reasons under their key.
#include "vinav/sensors/field_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace vinav {
namespace {

struct Inner {
  double rho = 0.5;
  bool IsValid(std::string* error) const { return FieldCheck(error).number("rho", rho, Bounds::open(0, 1)).ok(); }
};

struct Plain {  // a member whose reason is not of the "<field>: ..." form
  bool IsValid(std::string* error) const {
    if (error) *error = "ring descriptor: rings must be in [1, 32]";
    return false;
  }
};

TEST(FieldCheck, KeepsTheFirstBrokenRuleNamedByItsField) {
  std::string why;
  EXPECT_TRUE(FieldCheck(&why).number("a", 1.0, Bounds::positive()).integer("n", 3, 0, 12).ok());
  EXPECT_FALSE(FieldCheck(&why)
                   .number("a", 1.0, Bounds::positive())
                   .integer("n", 13, 0, 12)
                   .number("b", -1.0, Bounds::non_negative())
                   .ok());
  EXPECT_EQ(why, "n: expected an integer in [0, 12], got 13");
  EXPECT_FALSE(FieldCheck(&why).integer("k", 2, 3).ok());
  EXPECT_EQ(why, "k: expected an integer >= 3, got 2");
  EXPECT_FALSE(FieldCheck(&why).number("m", 4.0, Bounds::greater_than(5.0), "above depth_min").ok());
  EXPECT_EQ(why, "m: expected a number > 5 (above depth_min), got 4");
  EXPECT_FALSE(FieldCheck(&why).rule("grid_rows", false, "both 0 or both > 0").ok());
  EXPECT_EQ(why, "grid_rows: both 0 or both > 0");
  EXPECT_FALSE(FieldCheck(nullptr).number("a", 0.0, Bounds::positive()).ok());  // no reason asked for
}

TEST(FieldCheck, NumbersMustBeFinite) {
  std::string why;
  EXPECT_FALSE(FieldCheck(&why).number("h", std::numeric_limits<double>::quiet_NaN(), Bounds::any()).ok());
  EXPECT_EQ(why, "h: expected a number, got nan (values must be finite)");
  EXPECT_FALSE(FieldCheck(&why).number("t", std::numeric_limits<double>::infinity(), Bounds::non_negative()).ok());
  EXPECT_EQ(why, "t: expected a number >= 0, got inf (values must be finite)");
}

TEST(FieldCheck, MembersReasonsComeUnderTheMembersKey) {
  std::string why;
  Inner bad;
  bad.rho = 1.0;
  EXPECT_TRUE(FieldCheck(&why).member("fading", Inner{}).ok());
  EXPECT_FALSE(FieldCheck(&why).member("fading", bad).ok());
  EXPECT_EQ(why, "fading.rho: expected a number in (0, 1), got 1");
  EXPECT_FALSE(FieldCheck(&why).member("", bad).ok());  // the member's fields are keys of the struct itself
  EXPECT_EQ(why, "rho: expected a number in (0, 1), got 1");
  EXPECT_FALSE(FieldCheck(&why).member("ring", Plain{}).ok());
  EXPECT_EQ(why, "ring: ring descriptor: rings must be in [1, 32]");
}

TEST(FieldCheck, BoundsSayWhatTheyHold) {
  EXPECT_EQ(Bounds::open(0, 1).describe(), "in (0, 1)");
  EXPECT_EQ(Bounds::closed_open(0, 640).describe(), "in [0, 640)");
  EXPECT_EQ(Bounds::at_least(1).describe(), ">= 1");
  EXPECT_EQ(Bounds::any().describe(), "");
  EXPECT_TRUE(Bounds::closed_open(0, 640).contains(0));
  EXPECT_FALSE(Bounds::closed_open(0, 640).contains(640));
}

}  // namespace
}  // namespace vinav
