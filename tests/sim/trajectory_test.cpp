// Tests of the simulated trajectories: spline interpolation and continuity, exact derivatives against numeric
// ones, the robot's speed and heading, rigid attachment, waypoint files.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_utils.h"
#include "temp_files.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav::sim {
namespace {

// Numeric derivatives of a trajectory at t (central differences), to check the analytic ones.
struct NumericDerivatives {
  Vec3 v, a, omega_b, alpha_b;
};
NumericDerivatives numeric(const Trajectory& tr, double t, double h = 1e-4) {
  const KinematicState m = tr.Evaluate(t - h), c = tr.Evaluate(t), p = tr.Evaluate(t + h);
  NumericDerivatives d;
  d.v = (p.p_w - m.p_w) / (2 * h);
  d.a = (p.v_w - m.v_w) / (2 * h);
  d.omega_b = so3_log(m.q_w_b.conjugate() * p.q_w_b) / (2 * h);
  d.alpha_b = (p.omega_b - m.omega_b) / (2 * h);
  (void)c;
  return d;
}

TEST(PlanarSpline, InterpolatesWaypointsAndIsC2AtKnots) {
  for (const std::string name : {"ellipse", "polygon", "line"}) {
    const auto pts = paper_waypoints(name);
    const PlanarSpline s(pts, paper_scenario_closed(name), 0.25);
    ASSERT_EQ(s.knots().size(), s.points().size() + (s.closed() ? 1 : 0)) << name;
    for (size_t i = 0; i < s.points().size(); ++i) {
      Eigen::Vector2d p;
      s.Evaluate(s.knots()[i], &p, nullptr, nullptr, nullptr);
      EXPECT_LT((p - s.points()[i]).norm(), 1e-12) << name << " waypoint " << i;
    }
    for (size_t i = 1; i + 1 < s.knots().size(); ++i) {
      Eigen::Vector2d vl, vr, al, ar;
      s.Evaluate(s.knots()[i] - 1e-9, nullptr, &vl, &al, nullptr);
      s.Evaluate(s.knots()[i] + 1e-9, nullptr, &vr, &ar, nullptr);
      EXPECT_LT((vl - vr).norm(), 1e-6) << name << " knot " << i;
      EXPECT_LT((al - ar).norm(), 1e-5) << name << " knot " << i;
    }
    if (s.closed()) {  // periodic: start and end match to the second derivative
      Eigen::Vector2d p0, v0, a0, p1, v1, a1;
      s.Evaluate(0, &p0, &v0, &a0, nullptr);
      s.Evaluate(s.period(), &p1, &v1, &a1, nullptr);
      EXPECT_LT((p0 - p1).norm(), 1e-12);
      EXPECT_LT((v0 - v1).norm(), 1e-9);
      EXPECT_LT((a0 - a1).norm(), 1e-9);
    }
  }
}

TEST(PlanarSpline, RejectsDegenerateInput) {
  EXPECT_THROW(PlanarSpline({{0, 0}}, false, 0.25), std::invalid_argument);
  EXPECT_THROW(PlanarSpline({{0, 0}, {0, 0}}, false, 0.25), std::invalid_argument);
  EXPECT_THROW(PlanarSpline({{0, 0}, {1, 0}, {0, 0}}, true, 0.25), std::invalid_argument);
  EXPECT_THROW(PlanarSpline({{0, 0}, {1, 0}}, false, -1.0), std::invalid_argument);
  EXPECT_THROW(PlanarSpline({{0, 0}, {NAN, 0}}, false, 0.25), std::invalid_argument);
}

TEST(RobotTrajectory, AnalyticDerivativesMatchNumericOnes) {
  for (const std::string name : {"ellipse", "polygon"}) {
    const RobotTrajectory tr(paper_waypoints(name), test::closed_loop_options());
    for (double t = 0.37; t < tr.duration() - 0.1; t += 1.731) {
      const KinematicState st = tr.Evaluate(t);
      const NumericDerivatives d = numeric(tr, t);
      EXPECT_LT((st.v_w - d.v).norm(), 1e-7) << name << " t=" << t;
      EXPECT_LT((st.a_w - d.a).norm(), 1e-6) << name << " t=" << t;
      EXPECT_LT((st.omega_b - d.omega_b).norm(), 1e-7) << name << " t=" << t;
      EXPECT_LT((st.alpha_b - d.alpha_b).norm(), 1e-5) << name << " t=" << t;
    }
  }
}

TEST(RobotTrajectory, DrivesAtAboutTheNominalSpeedWithHeadingAlongThePath) {
  for (const std::string name : {"ellipse", "polygon"}) {
    const RobotTrajectory tr(paper_waypoints(name), test::closed_loop_options());
    EXPECT_GT(tr.min_speed(), 0.2) << name;   // the paper: 0.2-0.3 m/s
    EXPECT_LT(tr.max_speed(), 0.3) << name;
    for (double t = 0; t < tr.duration(); t += 2.3) {
      const KinematicState st = tr.Evaluate(t);
      const Vec3 forward = st.q_w_b * Vec3::UnitX();
      EXPECT_GT(forward.head<2>().normalized().dot(st.v_w.head<2>().normalized()), 1.0 - 1e-9);
      EXPECT_LT(std::abs(forward.z()), 0.03);  // pitch jitter only
      EXPECT_DOUBLE_EQ(st.p_w.z(), 0.30);
    }
  }
}

TEST(RobotTrajectory, LineIsStraightWithConstantHeading) {
  RobotPathOptions o;
  o.roll_amplitude_rad = o.pitch_amplitude_rad = 0.0;
  const RobotTrajectory tr(paper_waypoints("line"), o);
  EXPECT_NEAR(tr.duration(), 4.0, 0.01);  // 1 m at 0.25 m/s
  for (double t = 0; t <= tr.duration(); t += 0.1) {
    const KinematicState st = tr.Evaluate(t);
    EXPECT_EQ(st.p_w.x(), 0.0);
    EXPECT_LT((st.q_w_b * Vec3::UnitX() - Vec3(0, 1, 0)).norm(), 1e-12);  // heading +y
    EXPECT_LT(st.omega_b.norm(), 1e-12);
  }
  EXPECT_NEAR(tr.Evaluate(tr.duration()).p_w.y(), 1.0, 1e-12);
}

TEST(RobotTrajectory, ClosedPathsRepeatAndOpenOnesMustFit) {
  RobotPathOptions o = test::closed_loop_options();
  o.duration_s = 200.0;
  const RobotTrajectory loop(paper_waypoints("polygon"), o);
  const double T = loop.spline().period();
  ASSERT_LT(2 * T, 200.0);
  EXPECT_LT((loop.Evaluate(0.5).p_w - loop.Evaluate(0.5 + T).p_w).norm(), 1e-9);
  RobotPathOptions open;
  open.duration_s = 100.0;
  EXPECT_THROW(RobotTrajectory(paper_waypoints("line"), open), std::invalid_argument);
}

TEST(AttachedTrajectory, CameraStateIsTheExactRigidMotion) {
  const RobotTrajectory body(paper_waypoints("ellipse"), test::closed_loop_options());
  const Pose T_b_c = default_T_b_c();
  const AttachedTrajectory cam(body, T_b_c);
  for (double t = 1.1; t < body.duration() - 1; t += 7.7) {
    const KinematicState c = cam.Evaluate(t);
    const Pose expected = body.Evaluate(t).pose() * T_b_c;
    EXPECT_LT((c.p_w - expected.p).norm(), 1e-12);
    EXPECT_LT(rotation_angle(c.q_w_b, expected.q), 1e-12);
    const NumericDerivatives d = numeric(cam, t);
    EXPECT_LT((c.v_w - d.v).norm(), 1e-7);
    EXPECT_LT((c.a_w - d.a).norm(), 1e-6);
    EXPECT_LT((c.omega_b - d.omega_b).norm(), 1e-7);
  }
  // Camera optical axis along the body's forward axis, image y down.
  const KinematicState c0 = cam.Evaluate(0), b0 = body.Evaluate(0);
  EXPECT_GT((c0.q_w_b * Vec3::UnitZ()).dot(b0.q_w_b * Vec3::UnitX()), 0.9999);
  EXPECT_GT((c0.q_w_b * Vec3::UnitY()).dot(Vec3(0, 0, -1)), 0.999);
}

TEST(Waypoints, ReadsThePaperTableFormatAndPlainFiles) {
  test::TempDir dir;
  const auto paper = dir.write("polygon_control_points.csv",
                               "# Tables 9 and 10\nwaypoint,true_x,true_y,kinect_x,kinect_y\n1,0,0,0,0\n2,2.5,0,2.5,-0.16\n"
                               "3,3.7,1,3.9,1.5\n");
  const auto w = read_waypoints(paper);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[1], Eigen::Vector2d(2.5, 0));
  EXPECT_EQ(w[2], Eigen::Vector2d(3.7, 1));
  const auto plain = dir.write("w.txt", "0 0\n1.5 2\r\n# comment\n3,4\n");
  EXPECT_EQ(read_waypoints(plain).size(), 3u);
  const auto bad = dir.write("bad.csv", "x,y\n0,0\n1,oops\n");
  try {
    read_waypoints(bad);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
  }
  EXPECT_THROW(read_waypoints(dir.path() / "missing.csv"), InputError);
  EXPECT_THROW(read_waypoints(dir.write("one.csv", "1,2\n")), InputError);
}

TEST(Waypoints, PaperScenariosMatchTheTables) {
  // The copies in code against ../shared/data/paper_tables (values typed from Tables 5, 7, 9).
  EXPECT_EQ(paper_waypoints("line").back(), Eigen::Vector2d(0, 1));
  EXPECT_EQ(paper_waypoints("ellipse")[4], Eigen::Vector2d(-1, -7));
  EXPECT_EQ(paper_waypoints("polygon")[2], Eigen::Vector2d(3.7, 1));
  EXPECT_TRUE(paper_scenario_closed("polygon"));
  EXPECT_FALSE(paper_scenario_closed("line"));
  EXPECT_THROW(paper_waypoints("circle"), std::invalid_argument);
}

}  // namespace
}  // namespace vinav::sim
