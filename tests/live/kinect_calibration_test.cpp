// Kinect v1 raw disparity ↔ metres, registration into the RGB camera, and the calibration's checks.
#include "vinav/sensors/live/kinect_calibration.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vinav::live {
namespace {

TEST(KinectCalibration, RawDepthRoundTripWithinHalfAStep) {
  const KinectCalibration c = default_kinect_v1_calibration();
  std::string error;
  ASSERT_TRUE(c.IsValid(&error)) << error;
  for (double z = 0.55; z < 4.45; z += 0.013) {
    const std::uint16_t raw = kinect_depth_to_raw(z, c);
    const double back = kinect_raw_to_depth(raw, c);
    EXPECT_NEAR(back, z, 0.5 * kinect_depth_step(z, c) * 1.05) << z;
  }
  EXPECT_EQ(kinect_raw_to_depth(2047, c), 0.0);                        // no measurement
  EXPECT_EQ(kinect_raw_to_depth(kinect_depth_to_raw(0.3, c), c), 0.0);  // closer than depth_min
  EXPECT_EQ(kinect_raw_to_depth(1080, c), 0.0);                        // far beyond depth_max
  EXPECT_NEAR(kinect_depth_step(2.0, c), 0.0123, 1e-4);                // 3.07e-3 · z²
}

TEST(KinectCalibration, IdentityRegistrationKeepsEveryPixel) {
  KinectCalibration c = default_kinect_v1_calibration();
  c.rgb = c.ir;
  c.T_rgb_ir = Pose();
  cv::Mat raw(480, 640, CV_16UC1);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) raw.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(500 + (u + v) % 400);
  raw.at<std::uint16_t>(10, 10) = 2047;
  const cv::Mat d = register_kinect_depth(raw, c);
  ASSERT_EQ(d.type(), CV_32FC1);
  for (int v = 0; v < 480; v += 7)
    for (int u = 0; u < 640; u += 5)
      EXPECT_NEAR(d.at<float>(v, u), kinect_raw_to_depth(raw.at<std::uint16_t>(v, u), c), 1e-5);
  EXPECT_EQ(d.at<float>(10, 10), 0.0f);
}

TEST(KinectCalibration, PlaneSeenByTheIrCameraLandsWhereTheRgbCameraSeesIt) {
  // A plane z_ir = 2 m: every RGB pixel the IR camera covers must get the depth of that plane in the RGB frame,
  // computed independently by intersecting the RGB pixel's ray with the plane.
  const KinectCalibration c = default_kinect_v1_calibration();
  const double z = 2.0;
  cv::Mat raw(480, 640, CV_16UC1, cv::Scalar(kinect_depth_to_raw(z, c)));
  const double zq = kinect_raw_to_depth(raw.at<std::uint16_t>(0, 0), c);  // the quantised plane
  const cv::Mat d = register_kinect_depth(raw, c);
  const Pose T_ir_rgb = c.T_rgb_ir.inverse();
  const Vec3 n_ir(0, 0, 1);
  int filled = 0, inside = 0;
  for (int v = 40; v < 440; ++v)
    for (int u = 40; u < 600; ++u) {
      const Vec3 ray_rgb((u - c.rgb.cx) / c.rgb.fx, (v - c.rgb.cy) / c.rgb.fy, 1.0);
      const Vec3 ray_ir = T_ir_rgb.q * ray_rgb, o_ir = T_ir_rgb.p;
      const double s = (zq - n_ir.dot(o_ir)) / n_ir.dot(ray_ir);  // the point o + s·ray on the plane
      const Vec3 x_ir = o_ir + s * ray_ir;
      const double u_ir = c.ir.fx * x_ir.x() / x_ir.z() + c.ir.cx, v_ir = c.ir.fy * x_ir.y() / x_ir.z() + c.ir.cy;
      if (u_ir < 1 || v_ir < 1 || u_ir > 638 || v_ir > 478) continue;
      ++inside;
      const float got = d.at<float>(v, u);
      if (got == 0.0f) continue;
      ++filled;
      // Expected RGB-frame z is s (ray has z = 1); splatting to the nearest pixel moves ≤ 0.5 px along the plane.
      EXPECT_NEAR(got, s, 2e-3) << u << "," << v;
    }
  EXPECT_GT(inside, 200000);
  EXPECT_GT(filled, 0.98 * inside);  // the IR camera's finer pixels cover every RGB pixel of the overlap
}

TEST(KinectCalibration, InvalidSettingsAreNamed) {
  KinectCalibration c = default_kinect_v1_calibration();
  std::string error;
  c.disparity.c1 = 0.003;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_EQ(error, "disparity_c1: expected a number < 0 (depth grows with the raw value), got 0.003");
  c = default_kinect_v1_calibration();
  c.disparity.c0 = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_EQ(error.rfind("disparity_c0: expected a number > 0", 0), 0u) << error;
  c = default_kinect_v1_calibration();
  c.ir.fx = -1;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_EQ(error.rfind("ir.fx: ", 0), 0u) << error;
  c = default_kinect_v1_calibration();
  c.ir.width = 1280;  // a valid camera (cx, cy inside), not the Kinect's depth image
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_EQ(error, "ir: must be 640x480 (the Kinect v1 depth image)");
  c = default_kinect_v1_calibration();
  c.raw_invalid = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_EQ(error, "raw_invalid: expected an integer in [1, 2047], got 0");
}

}  // namespace
}  // namespace vinav::live
