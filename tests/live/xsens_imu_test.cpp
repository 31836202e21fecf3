// XsensImuOptions: the output rate's rule, named by its field.
#include "vinav/sensors/live/xsens_imu.h"

#include <gtest/gtest.h>

#include <string>

#include "test_utils.h"

namespace vinav::live {
namespace {

TEST(XsensImuOptions, TheOutputRateIsInZeroTo4000Hz) {
  XsensImuOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.output_rate_hz = 4000;  // the MT's highest rate: the upper end is closed
  EXPECT_EQ(test::why_invalid(o), "");
  o.output_rate_hz = 0;
  EXPECT_EQ(test::why_invalid(o), "output_rate_hz: expected a number in (0, 4000], got 0");
}

}  // namespace
}  // namespace vinav::live
