// The simulator's option rules: each IsValid names the field that breaks its range, with both ends as they are.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "test_utils.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/sim/renderer.h"
#include "vinav/sensors/sim/scene.h"
#include "vinav/sensors/sim/trajectory.h"
#include "vinav/sensors/sim/world_dataset.h"

namespace vinav::sim {
namespace {

TEST(RoomSceneOptions, RulesNameTheField) {
  RoomSceneOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.height_m = 10;  // [2, 10): the upper end is open
  EXPECT_EQ(test::why_invalid(o), "height_m: expected a number in [2, 10), got 10");
  o = RoomSceneOptions{};
  o.path_clearance_m = o.margin_m;
  EXPECT_EQ(test::why_invalid(o), "path_clearance_m: must be in [0.2, margin_m)");
  o = RoomSceneOptions{};
  o.interior_items = 201;
  EXPECT_EQ(test::why_invalid(o), "interior_items: expected an integer in [0, 200], got 201");
}

TEST(PoseSplineOptions, RulesNameTheField) {
  PoseSplineOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.degree = 8;
  EXPECT_EQ(test::why_invalid(o), "degree: expected an integer in [3, 7], got 8");
  o = PoseSplineOptions{};
  o.knot_spacing_s = 0;
  EXPECT_EQ(test::why_invalid(o), "knot_spacing_s: expected a number in (0, 100), got 0");
}

TEST(RenderOptions, RulesNameTheField) {
  RenderOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.shot_noise = 10;  // was worded together with colour_noise_dn; each is a field of its own now
  EXPECT_EQ(test::why_invalid(o), "shot_noise: expected a number in [0, 10), got 10");
  o = RenderOptions{};
  o.disparity_step = 0.1;
  EXPECT_EQ(test::why_invalid(o), "disparity_step: expected a number in [0, 0.1) (1/m), got 0.1");
  o = RenderOptions{};
  o.vignetting = 0;  // the closed end
  EXPECT_EQ(test::why_invalid(o), "");
}

TEST(ImuSynthOptions, RulesNameTheField) {
  ImuSynthOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.rate_hz = 10000;  // (0, 10000]: the upper end is closed
  EXPECT_EQ(test::why_invalid(o), "");
  o.rate_hz = 0;
  EXPECT_EQ(test::why_invalid(o), "rate_hz: expected a number in (0, 10000], got 0");
  o = ImuSynthOptions{};
  o.td_s = -1.5;  // CameraImuCalibration's rule
  EXPECT_EQ(test::why_invalid(o), "td_s: expected a number in [-1, 1], got -1.5");
}

TEST(RobotPathOptions, RulesNameTheField) {
  RobotPathOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.pitch_amplitude_rad = 0.3;  // was "jitter amplitudes must be ..." for roll and pitch alike
  EXPECT_EQ(test::why_invalid(o), "pitch_amplitude_rad: expected a number in [0, 0.3), got 0.3");
  o = RobotPathOptions{};
  o.body_height_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(test::why_invalid(o), "body_height_m: expected a number, got nan (values must be finite)");
}

TEST(SimWorldOptions, RulesNameTheField) {
  SimWorldOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.camera_hz = 120;  // (0, 120]
  EXPECT_EQ(test::why_invalid(o), "");
  o.png_compression = 10;
  EXPECT_EQ(test::why_invalid(o), "png_compression: expected an integer in [0, 9], got 10");
  o = SimWorldOptions{};
  o.room.margin_m = 0.5;
  EXPECT_EQ(test::why_invalid(o), "room.margin_m: expected a number in [0.8, 50), got 0.5");
}

}  // namespace
}  // namespace vinav::sim
