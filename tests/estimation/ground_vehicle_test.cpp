// The ground-vehicle motion constraint on a synthetic drive with accelerometer biases the filter does not know.
#include <gtest/gtest.h>

#include <vector>

#include "imu_test_constants.h"
#include "vinav/estimation/fusion.h"

namespace vinav {
namespace {

using test::kG;
using test::kStep;

// 10 s straight ahead at 0.25 m/s, level, heading 0.3 rad; the accelerometer carries a body-frame bias.
struct Drive {
  Quat q = so3_exp(Vec3(0, 0, 0.3));
  Vec3 v_w = q * Vec3(0.25, 0, 0);
  std::vector<ImuSample> imu;
  explicit Drive(const Vec3& accel_bias) {
    for (int k = 0; k <= 2000; ++k) {
      ImuSample s;
      s.t = k * kStep;
      s.accel = q.conjugate() * Vec3(0, 0, kG) + accel_bias;
      imu.push_back(s);
    }
  }
  Vec3 truth_p(Timestamp t) const { return v_w * (t * 1e-9); }
};

// Position error after the drive, split into along-track, sideways and vertical (body axes).
Vec3 final_error(const Drive& d, bool ground_vehicle, int* updates) {
  FusionOptions o;
  o.ground_vehicle = ground_vehicle;
  NavState x0;
  x0.q = d.q;
  x0.v = d.v_w;
  const FusionOutput out = run_loose_fusion(d.imu, {}, o, x0, initial_covariance(0.01, 0.01, 0.001, o.filter.imu));
  *updates = out.counts.ground_vehicle_updates;
  const StampedPose& last = out.body.back();
  return d.q.conjugate() * (last.p - d.truth_p(last.t));
}

TEST(GroundVehicle, HoldsTheSidewaysAndVerticalDriftOfAnUnknownAccelBias) {
  // Sideways and vertical bias: ½ b t² = 1.0 m and 0.5 m after 10 s on the IMU alone.
  const Drive d(Vec3(0, 0.02, 0.01));
  int updates = 0;
  const Vec3 free = final_error(d, false, &updates);
  EXPECT_EQ(updates, 0);
  EXPECT_NEAR(free.y(), 1.0, 0.05);
  EXPECT_NEAR(free.z(), 0.5, 0.05);
  const Vec3 held = final_error(d, true, &updates);
  EXPECT_EQ(updates, 100);  // one per 0.1 s
  EXPECT_LT(std::abs(held.y()), 0.05) << held.transpose();
  EXPECT_LT(std::abs(held.z()), 0.05) << held.transpose();
}

TEST(GroundVehicle, SaysNothingAboutTheAlongTrackAxis) {
  // A forward bias is invisible to the constraint: the along-track drift (½ b t² = 0.5 m) stays.
  const Drive d(Vec3(0.01, 0, 0));
  int updates = 0;
  const Vec3 free = final_error(d, false, &updates);
  const Vec3 held = final_error(d, true, &updates);
  EXPECT_NEAR(free.x(), 0.5, 0.05);
  EXPECT_NEAR(held.x(), free.x(), 0.05);
  EXPECT_LT(held.tail<2>().norm(), 0.01);
}

TEST(GroundVehicle, BadOptionsAreRefusedByName) {
  FusionOptions o;
  o.ground_vehicle_sigma_mps = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("ground_vehicle_sigma_mps"), std::string::npos) << why;
}

}  // namespace
}  // namespace vinav
