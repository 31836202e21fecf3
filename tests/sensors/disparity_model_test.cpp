// DisparityModel: the Kinect disparity coefficients' one rule (c0 > 0, c1 < 0), named by their config keys.
#include "vinav/sensors/disparity_model.h"

#include <gtest/gtest.h>

#include <string>

#include "test_utils.h"

namespace vinav {
namespace {

TEST(DisparityModel, TheDefaultIsValidAndEachCoefficientIsNamed) {
  DisparityModel d;
  EXPECT_EQ(test::why_invalid(d), "");
  d.c0 = 0;  // > 0: the lower end is open
  EXPECT_EQ(test::why_invalid(d), "disparity_c0: expected a number > 0 (depth z = 1 / (c0 + c1 raw)), got 0");
  d = DisparityModel{};
  d.c1 = 0;  // < 0: the upper end is open
  EXPECT_EQ(test::why_invalid(d), "disparity_c1: expected a number < 0 (depth grows with the raw value), got 0");
}

}  // namespace
}  // namespace vinav
