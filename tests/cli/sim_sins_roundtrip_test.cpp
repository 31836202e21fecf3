// Round trip simulator -> SINS: noise-free IMU samples of a known trajectory, integrated by the back end's
// strapdown mechanisation (estimation/sins.h) from the true initial state, reproduce the trajectory.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_utils.h"
#include "vinav/estimation/sins.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav::sim {
namespace {

struct DeadReckoningError {
  double max_position_m = 0, max_attitude_rad = 0, max_velocity_mps = 0;
};

DeadReckoningError dead_reckon(const Trajectory& truth, double rate_hz, double gravity = kStandardGravity) {
  ImuSynthOptions o;
  o.rate_hz = rate_hz;
  o.gravity_mps2 = gravity;
  o.white_noise = o.bias_drift = o.initial_bias = false;
  const std::vector<ImuSample> imu = synthesize_imu(truth, ImuNoiseParams{}, o);
  SinsOptions so;
  so.gravity_mps2 = gravity;
  const Sins sins(so);
  const KinematicState s0 = truth.Evaluate(0.0);
  NavState x;
  x.t = imu.front().t;
  x.q = s0.q_w_b;
  x.v = s0.v_w;
  x.p = s0.p_w;
  DeadReckoningError e;
  for (size_t k = 1; k < imu.size(); ++k) {
    sins.step(x, imu[k - 1], imu[k]);
    const KinematicState s = truth.Evaluate(static_cast<double>(imu[k].t - imu.front().t) * 1e-9);
    e.max_position_m = std::max(e.max_position_m, (x.p - s.p_w).norm());
    e.max_velocity_mps = std::max(e.max_velocity_mps, (x.v - s.v_w).norm());
    e.max_attitude_rad = std::max(e.max_attitude_rad, rotation_angle(x.q, s.q_w_b));
  }
  return e;
}

TEST(SimSinsRoundTrip, PlanarLoopWithoutJitterIsReproducedTightly) {
  // The paper's polygon, one loop (47 s at 0.25 m/s), yaw only: slow rates, tiny discretisation error.
  RobotPathOptions p = test::closed_loop_options();
  p.roll_amplitude_rad = p.pitch_amplitude_rad = 0.0;
  const RobotTrajectory tr(paper_waypoints("polygon"), p);
  const DeadReckoningError e = dead_reckon(tr, 100.0);
  std::cout << "[ figures  ] polygon loop " << tr.duration() << " s, no jitter, 100 Hz: position "
            << e.max_position_m * 1000 << " mm, velocity " << e.max_velocity_mps * 1000 << " mm/s, attitude "
            << e.max_attitude_rad * 1e6 << " urad\n";
  EXPECT_LT(e.max_attitude_rad, 1e-5);  // measured 4.1 µrad (yaw, harmless to position)
  EXPECT_LT(e.max_position_m, 1e-4);    // measured 0.012 mm after 47 s
}

TEST(SimSinsRoundTrip, JitteringLoopConvergesAtSecondOrderInTheStep) {
  // With the default pitch/roll jitter (1.9 Hz) the residual is the mechanisation's discretisation error of
  // point-sampled rates: it must shrink like h² (16x for 4x the rate), so it is not a modelling mismatch.
  const RobotTrajectory tr(paper_waypoints("polygon"), test::closed_loop_options());
  const DeadReckoningError e100 = dead_reckon(tr, 100.0), e400 = dead_reckon(tr, 400.0);
  std::cout << "[ figures  ] polygon loop " << tr.duration() << " s, default jitter: 100 Hz position "
            << e100.max_position_m * 1000 << " mm, velocity " << e100.max_velocity_mps * 1000 << " mm/s, attitude "
            << e100.max_attitude_rad * 1e6 << " urad; 400 Hz " << e400.max_position_m * 1000 << " mm, "
            << e400.max_attitude_rad * 1e6 << " urad\n";
  EXPECT_LT(e100.max_attitude_rad, 5e-5);   // measured 29 µrad
  EXPECT_LT(e100.max_position_m, 0.1);      // measured 63 mm after 47 s of pure dead reckoning
  EXPECT_LT(e100.max_velocity_mps, 5e-3);
  EXPECT_LT(e400.max_position_m, e100.max_position_m / 10.0);
  EXPECT_LT(e400.max_attitude_rad, e100.max_attitude_rad / 10.0);
}

TEST(SimSinsRoundTrip, CameraFrameWithLeverArmIsReproduced) {
  // The camera frame 10 cm ahead of and 20 cm above the IMU: its specific force includes the lever-arm terms;
  // without jitter they are the centripetal terms of the turns.
  RobotPathOptions p = test::closed_loop_options();
  p.roll_amplitude_rad = p.pitch_amplitude_rad = 0.0;
  const RobotTrajectory tr(paper_waypoints("ellipse"), p);
  const AttachedTrajectory cam(tr, default_T_b_c());
  const DeadReckoningError e = dead_reckon(cam, 100.0);
  std::cout << "[ figures  ] ellipse loop " << tr.duration() << " s, camera frame, no jitter, 100 Hz: position "
            << e.max_position_m * 1000 << " mm, attitude " << e.max_attitude_rad * 1e6 << " urad\n";
  EXPECT_LT(e.max_attitude_rad, 2e-6);  // measured 0.44 µrad
  EXPECT_LT(e.max_position_m, 5e-4);    // measured 0.13 mm after 74 s
}

TEST(SimSinsRoundTrip, SplineImuOfSampledPosesIsAsGoodAsTheAnalyticImu) {
  // Poses sampled at 100 Hz -> smoothing spline -> IMU -> SINS (the "semi-real" path of `vinav simulate imu`):
  // dead reckoning on the spline IMU stays as close to the sampled poses as dead reckoning on the exact IMU.
  RobotPathOptions p = test::closed_loop_options();
  p.duration_s = 20.0;
  const RobotTrajectory tr(paper_waypoints("ellipse"), p);
  const std::vector<StampedPose> poses = test::sample_poses_100hz(tr, 2000);
  PoseSplineOptions so;
  so.knot_spacing_s = 0.05;
  const PoseSpline spline(poses, so);
  double max_pose = 0;
  for (const auto& sp : poses) max_pose = std::max(max_pose, (spline.Evaluate(sp.t * 1e-9).p_w - sp.p).norm());
  const DeadReckoningError exact = dead_reckon(tr, 100.0);
  const DeadReckoningError fitted = dead_reckon(spline, 100.0);
  // SINS on the spline IMU, compared with the original analytic trajectory:
  ImuSynthOptions o;
  o.white_noise = o.bias_drift = o.initial_bias = false;
  const std::vector<ImuSample> imu = synthesize_imu(spline, ImuNoiseParams{}, o);
  const SinsOptions sopt;  // the default gravity is the simulator's
  const Sins sins(sopt);
  NavState x;
  const KinematicState s0 = spline.Evaluate(0);
  x.t = imu.front().t;
  x.q = s0.q_w_b;
  x.v = s0.v_w;
  x.p = s0.p_w;
  double max_vs_truth = 0;
  for (size_t k = 1; k < imu.size(); ++k) {
    sins.step(x, imu[k - 1], imu[k]);
    max_vs_truth = std::max(max_vs_truth, (x.p - tr.Evaluate((imu[k].t - imu.front().t) * 1e-9).p_w).norm());
  }
  std::cout << "[ figures  ] 20 s ellipse: spline vs poses " << max_pose * 1000 << " mm; SINS on exact IMU "
            << exact.max_position_m * 1000 << " mm; SINS on spline IMU vs spline " << fitted.max_position_m * 1000
            << " mm, vs truth " << max_vs_truth * 1000 << " mm\n";
  EXPECT_LT(max_pose, 1e-4);
  EXPECT_LT(max_vs_truth, 1.5 * exact.max_position_m + 1e-3);
  EXPECT_LT(fitted.max_attitude_rad, 2.0 * exact.max_attitude_rad + 1e-6);
}

}  // namespace
}  // namespace vinav::sim
