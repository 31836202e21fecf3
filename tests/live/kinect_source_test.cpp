// KinectSource against the real libfreenect on a machine with no Kinect: the no-device error is clear.
#include "vinav/sensors/live/kinect_source.h"

#include <gtest/gtest.h>

#include "vinav/sensors/live/device_error.h"

namespace vinav::live {
namespace {

TEST(KinectSource, NoDeviceIsAClearError) {
  HostClock clock;
  try {
    KinectSource kinect(KinectOptions{}, clock);
    GTEST_SKIP() << "a Kinect is attached: the no-device path cannot be tested here";
  } catch (const DeviceError& e) {
    const std::string msg = e.what();
    // No USB at all (a container without /dev/bus/usb) or USB without a Kinect: both must say what to check.
    if (e.kind() == DeviceError::Kind::Io) {
      EXPECT_NE(msg.find("libusb"), std::string::npos) << msg;
    } else {
      EXPECT_EQ(e.kind(), DeviceError::Kind::NotFound) << msg;
      EXPECT_NE(msg.find("libfreenect sees 0 Kinects"), std::string::npos) << msg;
      EXPECT_NE(msg.find("045e:02ae"), std::string::npos) << msg;
    }
  }
}

TEST(KinectSource, InvalidOptionsAreRejectedBeforeOpening) {
  HostClock clock;
  KinectOptions o;
  o.queue_capacity = 0;
  try {
    KinectSource kinect(o, clock);
    ADD_FAILURE() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_EQ(e.kind(), DeviceError::Kind::BadSettings);
    EXPECT_NE(std::string(e.what()).find("queue_capacity"), std::string::npos) << e.what();
  }
  o = KinectOptions{};
  o.stall_timeout = std::chrono::milliseconds(0);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "stall_timeout: expected an integer >= 1, got 0");
  o = KinectOptions{};
  o.calibration.disparity.c1 = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why.rfind("calibration.disparity_c1: expected a number < 0", 0), 0u) << why;
}

}  // namespace
}  // namespace vinav::live
