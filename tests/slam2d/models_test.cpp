// 2-D SLAM models and simulator: Jacobians against central differences, wrap, footprint, and the true path's
// facts stated in ../shared/data/bailey_slam/README.md ("Ground truth").
#include <gtest/gtest.h>

#include <set>

#include "test_world.h"
#include "test_utils.h"
#include "vinav/estimation/slam2d/models.h"
#include "vinav/estimation/slam2d/simulator.h"

namespace vinav::slam2d {
namespace {

using Vec = Eigen::VectorXd;
const std::function<Vec(const Vec&, const Vec&)> add = [](const Vec& a, const Vec& d) { return Vec(a + d); };
constexpr double kPi = 3.14159265358979323846;

TEST(Slam2dModels, WrapAngleIsInHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2 * kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-15);    // +π stays
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-15);   // −π maps to +π
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12);
  }
}

TEST(Slam2dModels, VehicleJacobiansMatchNumeric) {
  const Pose2 x0(1.0, -2.0, 0.7);
  const double v = 2.7, g = -0.3, B = 4.0, dt = 0.025;
  Eigen::Matrix3d Fx;
  Eigen::Matrix<double, 3, 2> Fu;
  predict_vehicle(x0, v, g, B, dt, &Fx, &Fu);
  const auto fx = [&](const Vec& x) { return Vec(predict_vehicle(x, v, g, B, dt)); };
  test::expect_jacobian_near("Fx", Fx, test::numeric_jacobian<Vec>(fx, add, Vec(x0), 3), 1e-8);
  const auto fu = [&](const Vec& u) { return Vec(predict_vehicle(x0, u[0], u[1], B, dt)); };
  test::expect_jacobian_near("Fu", Fu, test::numeric_jacobian<Vec>(fu, add, Vec(Eigen::Vector2d(v, g)), 2), 1e-8);
  // The heading rate is V sin(G) / B and the translation uses φ + G.
  const Pose2 x1 = predict_vehicle(Pose2::Zero(), 3.0, 0.2, 4.0, 1.0);
  EXPECT_NEAR(x1.z(), 3.0 * std::sin(0.2) / 4.0, 1e-15);
  EXPECT_NEAR(x1.y(), 3.0 * std::sin(0.2), 1e-15);
}

TEST(Slam2dModels, ObservationJacobiansMatchNumeric) {
  const Pose2 x0(1.0, -2.0, 0.4);
  const Point2 l0(12.0, 3.5);
  Eigen::Matrix<double, 2, 3> Hv;
  Eigen::Matrix2d Hl;
  const RangeBearing z = observe_landmark(x0, l0, &Hv, &Hl);
  EXPECT_NEAR(z.x(), (l0 - x0.head<2>()).norm(), 1e-12);
  const auto hx = [&](const Vec& x) { return Vec(observe_landmark(x, l0)); };
  const auto hl = [&](const Vec& l) { return Vec(observe_landmark(x0, l)); };
  test::expect_jacobian_near("Hv", Hv, test::numeric_jacobian<Vec>(hx, add, Vec(x0), 3), 1e-8);
  test::expect_jacobian_near("Hl", Hl, test::numeric_jacobian<Vec>(hl, add, Vec(l0), 2), 1e-8);
  // Initialisation inverts the observation.
  Eigen::Matrix<double, 2, 3> Gv;
  Eigen::Matrix2d Gz;
  EXPECT_LT((landmark_from_observation(x0, z, &Gv, &Gz) - l0).norm(), 1e-12);
  const auto gx = [&](const Vec& x) { return Vec(landmark_from_observation(x, z)); };
  const auto gz = [&](const Vec& zz) { return Vec(landmark_from_observation(x0, zz)); };
  test::expect_jacobian_near("Gv", Gv, test::numeric_jacobian<Vec>(gx, add, Vec(x0), 3), 1e-7);
  test::expect_jacobian_near("Gz", Gz, test::numeric_jacobian<Vec>(gz, add, Vec(z), 2), 1e-7);
  EXPECT_THROW(observe_landmark(x0, x0.head<2>()), std::invalid_argument);
}

TEST(Slam2dModels, FootprintIsFrontHalfPlaneWithinRange) {
  const Pose2 x(0.0, 0.0, kPi / 2);  // heading +y
  EXPECT_TRUE(landmark_visible(x, Point2(0.0, 29.9), 30.0));
  EXPECT_FALSE(landmark_visible(x, Point2(0.0, 30.0), 30.0));    // strict range
  EXPECT_FALSE(landmark_visible(x, Point2(0.0, -5.0), 30.0));    // behind
  EXPECT_FALSE(landmark_visible(Pose2::Zero(), Point2(0.0, 5.0), 30.0));  // on the boundary line: not in front
  EXPECT_TRUE(landmark_visible(Pose2::Zero(), Point2(1e-9, 5.0), 30.0));
  EXPECT_TRUE(landmark_visible(x, Point2(20.0, 0.1), 30.0));
  EXPECT_FALSE(landmark_visible(x, Point2(22.0, 22.0), 30.0));   // inside the box, outside the disc
}

// The facts README "Ground truth" states for the default configuration.
TEST(Slam2dSimulator, TruePathMatchesTheReferenceFacts) {
  const World world = test::web_map();
  SimOptions opt;
  Simulator sim(world, opt, 7);
  WaypointSteering probe(opt.vehicle, 1);
  SimStep s;
  int steps = 0, scans = 0, saturated = 0, empty_scans = 0;
  std::set<int> seen;
  Pose2 x = Pose2::Zero();
  std::vector<int> switches;
  while (sim.next(&s)) {
    ++steps;
    // An independent steering controller on the same true pose reproduces the steering.
    probe.step(x, world.waypoints);
    EXPECT_DOUBLE_EQ(probe.steering(), s.g_true);
    if (probe.switched()) switches.push_back(s.step);
    x = s.truth;
    if (std::abs(s.g_true) >= opt.vehicle.max_steer) ++saturated;
    if (s.scan) {
      ++scans;
      if (s.observations.empty()) ++empty_scans;
      for (const Observation& o : s.observations) seen.insert(o.landmark_id);
    }
  }
  EXPECT_EQ(steps, 8779);
  EXPECT_EQ(scans, 975);
  EXPECT_EQ(empty_scans, 231);
  EXPECT_EQ(saturated, 504);
  EXPECT_EQ(seen.size(), 30u);
  for (int never : {18, 19, 20, 30, 33}) EXPECT_EQ(seen.count(never), 0u) << never;  // lm19,20,21,31,34 (1-based)
  const std::vector<int> expected = {596, 1068, 1629, 2023, 2525, 2900, 3419, 3954, 4391,
                                     5052, 5617, 6092, 6585, 7102, 7615, 8266, 8778};
  // The controller switches waypoint one step after the step that reaches it.
  ASSERT_EQ(switches.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(switches[i] - 1, expected[i]) << "wp" << i + 1;
  EXPECT_NEAR(s.truth.x(), -17.999, 5e-4);
  EXPECT_NEAR(s.truth.y(), -52.301, 5e-4);
  EXPECT_NEAR(s.truth.z(), 1.0462, 5e-5);
}

TEST(Slam2dSimulator, NoiseIsDeterministicPerSeedAndTruthIsNot) {
  const World world = test::web_map();
  SimOptions opt;
  Simulator a(world, opt, 11), b(world, opt, 11), c(world, opt, 12);
  SimStep sa, sb, sc;
  int differ = 0;
  for (int k = 0; k < 500; ++k) {
    ASSERT_TRUE(a.next(&sa) && b.next(&sb) && c.next(&sc));
    EXPECT_EQ(sa.g_noisy, sb.g_noisy);
    EXPECT_EQ(sa.v_noisy, sb.v_noisy);
    EXPECT_EQ(sa.truth, sc.truth);  // the true path does not depend on the seed
    ASSERT_EQ(sa.observations.size(), sb.observations.size());
    for (size_t i = 0; i < sa.observations.size(); ++i) EXPECT_EQ(sa.observations[i].z, sb.observations[i].z);
    differ += sa.v_noisy != sc.v_noisy;
  }
  EXPECT_EQ(differ, 500);
}

TEST(Slam2dSimulator, LoopsRestartAtTheFirstWaypoint) {
  const World world = test::web_map();
  SimOptions opt;
  opt.loops = 2;
  const TruePath two = simulate_true_path(world, opt);
  opt.loops = 1;
  const TruePath one = simulate_true_path(world, opt);
  ASSERT_GT(two.poses.size(), one.poses.size() + 8000);
  for (size_t k = 0; k < one.poses.size(); ++k) ASSERT_EQ(one.poses[k], two.poses[k]) << k;
  EXPECT_EQ(two.loop.back(), 1);
  // Control point 2 (75, 60) is passed once per loop, 3.55 m off the path.
  EXPECT_NEAR(closest_approach(two, Point2(75, 60), 0).distance, 3.5476, 1e-3);
  EXPECT_EQ(closest_approach(two, Point2(75, 60), 0).step, 3290);
  EXPECT_LT(closest_approach(two, Point2(75, 60), 1).distance, 4.0);
}

TEST(Slam2dSimulator, RejectsInvalidInput) {
  World empty;
  EXPECT_THROW(Simulator(empty, SimOptions{}, 1), std::invalid_argument);
  SimOptions bad;
  bad.sigma_r = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_FALSE(why.empty());
  EXPECT_THROW(Simulator(test::web_map(), bad, 1), std::invalid_argument);
}

}  // namespace
}  // namespace vinav::slam2d
