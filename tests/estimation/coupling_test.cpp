// Loose coupling: every measurement Jacobian against numeric differentiation, camera/body conversions,
// anchoring, re-anchoring and relative updates through clones.
#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>
#include <random>

#include "test_utils.h"
#include "imu_test_constants.h"

namespace vinav {
namespace {

using test::kG;
using test::kStep;

struct Aug {  // state + one clone, for numeric Jacobians over the 21-D error
  NavState x;
  Pose clone;
};

Aug aug_plus(const Aug& a, const Eigen::VectorXd& d) {
  return Aug{a.x.boxplus(d.head<15>()), a.clone.boxplus(d.tail<6>())};
}

TEST(Coupling, AbsoluteJacobianMatchesNumeric) {
  NavState x;
  x.q = so3_exp(Vec3(0.4, -0.2, 1.3));
  x.p = Vec3(1, -2, 0.5);
  const Pose z = x.pose().boxplus((Vec6() << 0.01, 0.02, -0.01, 0.003, -0.002, 0.004).finished());
  const LinearMeasurement m = absolute_pose_measurement(x, 15, z, Mat6::Identity());
  std::function<Eigen::VectorXd(const NavState&)> h = [&](const NavState& s) -> Eigen::VectorXd {
    return x.pose().boxminus(s.pose());
  };
  std::function<NavState(const NavState&, const Eigen::VectorXd&)> plus = [](const NavState& s,
                                                                             const Eigen::VectorXd& d) {
    return s.boxplus(d);
  };
  test::expect_jacobian_near("H_abs", m.H, test::numeric_jacobian<NavState>(h, plus, x, 15), 1e-6);
  EXPECT_LT((m.r - x.pose().boxminus(z)).norm(), 1e-15);
}

TEST(Coupling, RelativeJacobianMatchesNumeric) {
  Aug a;
  a.x.q = so3_exp(Vec3(0.4, -0.2, 1.3));
  a.x.p = Vec3(1, -2, 0.5);
  a.clone = Pose(so3_exp(Vec3(-0.3, 0.5, 0.2)), Vec3(0.2, 0.1, -0.7));
  const Pose pred = a.clone.inverse() * a.x.pose();
  const LinearMeasurement m = relative_pose_measurement(a.x, StampedPose{0, a.clone.q, a.clone.p}, 0, 21, pred, Mat6::Identity());
  std::function<Eigen::VectorXd(const Aug&)> h = [&](const Aug& s) -> Eigen::VectorXd {
    return pred.boxminus(s.clone.inverse() * s.x.pose());
  };
  std::function<Aug(const Aug&, const Eigen::VectorXd&)> plus = aug_plus;
  test::expect_jacobian_near("H_rel", m.H, test::numeric_jacobian<Aug>(h, plus, a, 21), 1e-6);
}

TEST(Coupling, ZeroVelocityJacobian) {
  NavState x;
  x.v = Vec3(0.1, -0.2, 0.3);
  const LinearMeasurement m = zero_velocity_measurement(x, 15, 0.01);
  std::function<Eigen::VectorXd(const NavState&)> h = [&](const NavState& s) -> Eigen::VectorXd {
    return s.v - x.v;
  };
  std::function<NavState(const NavState&, const Eigen::VectorXd&)> plus = [](const NavState& s,
                                                                             const Eigen::VectorXd& d) {
    return s.boxplus(d);
  };
  test::expect_jacobian_near("H_zupt", m.H, test::numeric_jacobian<NavState>(h, plus, x, 15), 1e-8);
  EXPECT_LT((m.r + x.v).norm(), 1e-15);
}

TEST(Coupling, GroundVehicleJacobian) {
  NavState x;
  x.q = so3_exp(Vec3(0.05, -0.1, 0.8));
  x.v = Vec3(0.2, 0.15, -0.03);
  const LinearMeasurement m = ground_vehicle_measurement(x, 21, 0.02);  // with one clone: its columns stay zero
  std::function<Eigen::VectorXd(const NavState&)> h = [](const NavState& s) -> Eigen::VectorXd {
    return (s.q.conjugate() * s.v).tail<2>();
  };
  std::function<NavState(const NavState&, const Eigen::VectorXd&)> plus = [](const NavState& s,
                                                                             const Eigen::VectorXd& d) {
    return s.boxplus(d.head<15>());
  };
  test::expect_jacobian_near("H_ground_vehicle", m.H, test::numeric_jacobian<NavState>(h, plus, x, 21), 1e-8);
  EXPECT_LT((m.r + h(x)).norm(), 1e-15);
  EXPECT_NEAR(m.R(1, 1), 0.02 * 0.02, 1e-18);
}

TEST(Coupling, CameraToBodyConversionsAndTheirCovariances) {
  const Pose T_b_c(so3_exp(Vec3(1.2, -0.3, 0.4)), Vec3(0.05, -0.02, 0.1));
  const Pose T_w_c(so3_exp(Vec3(0.1, 0.7, -0.2)), Vec3(1, 2, 3));
  Pose T_w_b;
  Mat6 cov_b;
  Eigen::Matrix<double, 6, 6> cov_c = Mat6::Identity();
  camera_to_body_absolute(T_w_c, cov_c, T_b_c, &T_w_b, &cov_b);
  EXPECT_LT((T_w_b * T_b_c).boxminus(T_w_c).norm(), 1e-12);
  // Jacobian of the conversion, numerically: d ↦ (T_w_c ⊞ d) T_c_b ⊟ T_w_b.
  std::function<Eigen::VectorXd(const Pose&)> fa = [&](const Pose& p) -> Eigen::VectorXd {
    return T_w_b.boxminus(p * T_b_c.inverse());
  };
  std::function<Pose(const Pose&, const Eigen::VectorXd&)> plus = [](const Pose& p, const Eigen::VectorXd& d) {
    return p.boxplus(d);
  };
  const Eigen::MatrixXd Ja = test::numeric_jacobian<Pose>(fa, plus, T_w_c, 6);
  EXPECT_LT((cov_b - Ja * Ja.transpose()).cwiseAbs().maxCoeff(), 1e-8);
  const Pose T_cc(so3_exp(Vec3(0.02, -0.05, 0.1)), Vec3(0.1, 0.0, -0.05));
  Pose T_bb;
  camera_to_body_relative(T_cc, cov_c, T_b_c, &T_bb, &cov_b);
  EXPECT_LT((T_b_c * T_cc).boxminus(T_bb * T_b_c).norm(), 1e-12);
  std::function<Eigen::VectorXd(const Pose&)> fr = [&](const Pose& p) -> Eigen::VectorXd {
    return T_bb.boxminus(T_b_c * p * T_b_c.inverse());
  };
  const Eigen::MatrixXd Jr = test::numeric_jacobian<Pose>(fr, plus, T_cc, 6);
  EXPECT_LT((cov_b - Jr * Jr.transpose()).cwiseAbs().maxCoeff(), 1e-8);
}

Mat15 prior() {
  Vec15 s;
  s << Vec3::Constant(0.01), Vec3::Constant(0.05), Vec3::Constant(0.01), Vec3::Constant(1e-3), Vec3::Constant(0.05);
  return s.cwiseAbs2().asDiagonal();
}

// A body moving at constant velocity (level); a camera rotated against the body; VO in its own world.
struct MovingRig {
  MovingRig(CouplingOptions::Mode mode, const Pose& T_vo_w) : f(FilterOptions{}), T_vo_w(T_vo_w) {
    co.mode = mode;
    co.T_b_c = Pose(so3_exp(Vec3(-M_PI / 2, 0, -M_PI / 2)), Vec3(0.1, 0, 0.05));
    coupling = std::make_unique<LooseCoupling>(co);
    NavState x;
    x.v = v;
    f.initialize(x, prior(), ImuSample{0, Vec3::Zero(), Vec3(0, 0, kG)});
  }
  Pose truth(Timestamp t) const { return Pose(Quat::Identity(), v * (t * 1e-9)); }
  EpochReport frame(bool ok = true, bool new_segment = false) {
    for (int i = 0; i < 20; ++i) f.propagate(ImuSample{t += kStep, Vec3::Zero(), Vec3(0, 0, kG)});
    PoseMeasurement m;
    m.t_ref = m.t_cur = t;
    const Pose T_vo_c = T_vo_w * truth(t) * co.T_b_c;
    m.q = T_vo_c.q;
    m.p = T_vo_c.p;
    m.cov = Mat6::Identity() * 1e-6;
    if (!ok) m.status = PoseMeasurement::Status::TooFewMatches;
    m.new_segment = new_segment;
    return coupling->apply(f, m, &anchored);
  }
  Vec3 v = Vec3(0.5, 0.2, 0.0);
  CouplingOptions co;
  ErrorStateFilter f;
  Pose T_vo_w;
  std::unique_ptr<LooseCoupling> coupling;
  Timestamp t = 0;
  bool anchored = false;
};

TEST(Coupling, AbsoluteAnchorsTheVoWorldAndReanchorsAfterAFailure) {
  MovingRig rig(CouplingOptions::Mode::Absolute, Pose(so3_exp(Vec3(0.3, -0.1, 2.0)), Vec3(4, -1, 2)));
  EXPECT_EQ(rig.frame().outcome, EpochReport::Outcome::Coasting);
  EXPECT_TRUE(rig.anchored);
  for (int i = 0; i < 10; ++i) {
    const EpochReport r = rig.frame();
    EXPECT_EQ(r.dof, 6);
    EXPECT_FALSE(rig.anchored);
  }
  EXPECT_LT((rig.f.state().p - rig.truth(rig.t).p).norm(), 1e-3);
  EXPECT_EQ(rig.frame(false).outcome, EpochReport::Outcome::Coasting);
  // VO restarts in a different world: the next good frame re-anchors instead of pulling the filter.
  rig.T_vo_w = Pose(so3_exp(Vec3(0, 0, -1.0)), Vec3(0, 3, 0));
  rig.frame();
  EXPECT_TRUE(rig.anchored);
  EXPECT_EQ(rig.coupling->reanchors(), 1);
  for (int i = 0; i < 5; ++i) EXPECT_LT(rig.frame().nis, 30.0);
  EXPECT_LT((rig.f.state().p - rig.truth(rig.t).p).norm(), 1e-3);
}

TEST(Coupling, ANewVoSegmentReanchorsAbsoluteAndStartsANewRelativeChain) {
  // The VO restarted (a visual outage: no failed frame reached the filter), in a different world.
  for (const bool reanchor_option : {true, false}) {
    MovingRig rig(CouplingOptions::Mode::Absolute, Pose(so3_exp(Vec3(0.3, -0.1, 2.0)), Vec3(4, -1, 2)));
    rig.co.reanchor_after_failure = reanchor_option;
    rig.coupling = std::make_unique<LooseCoupling>(rig.co);
    for (int i = 0; i < 5; ++i) rig.frame();
    rig.T_vo_w = Pose(so3_exp(Vec3(0, 0, -1.0)), Vec3(0, 3, 0));
    EXPECT_EQ(rig.frame(true, true).outcome, EpochReport::Outcome::Coasting);
    EXPECT_TRUE(rig.anchored) << "re-anchors whatever reanchor_after_failure says";
    EXPECT_EQ(rig.coupling->reanchors(), 1);
    for (int i = 0; i < 5; ++i) EXPECT_LT(rig.frame().nis, 30.0);
    EXPECT_LT((rig.f.state().p - rig.truth(rig.t).p).norm(), 1e-3);
  }
  // Relative: consecutive absolute poses become motions, but none across the restart.
  MovingRig rel(CouplingOptions::Mode::Relative, Pose(so3_exp(Vec3(0.3, -0.1, 2.0)), Vec3(4, -1, 2)));
  for (int i = 0; i < 5; ++i) rel.frame();
  rel.T_vo_w = Pose(so3_exp(Vec3(0, 0, -1.0)), Vec3(0, 3, 0));
  EXPECT_EQ(rel.frame(true, true).outcome, EpochReport::Outcome::Coasting);
  for (int i = 0; i < 5; ++i) {
    const EpochReport r = rel.frame();
    EXPECT_EQ(r.outcome, EpochReport::Outcome::Applied);
    EXPECT_LT(r.nis, 30.0);
  }
  EXPECT_LT((rel.f.state().v - rel.v).norm(), 0.01);
}

// A VO world whose offset W drifts as a random walk (step covariance Qw) and frames with their own error R, fed as
// PoseMeasurement::cov / cov_own / cov_motion say: the offset coupling's innovations must be χ²(6) (NIS ≈ 6), while
// the absolute coupling, which takes the world as fixed, is far over-confident on the same frames.
struct DriftingWorldFigures {
  double nis = 0, nees = 0;  // means over epochs and seeds: NIS (6-D), NEES of [δp, δv, φ] (9-D)
};

// The body drives a circle (yaw rate omega, forward speed u; its IMU constant in the body), a frame every
// steps_per_frame IMU samples. Relative coupling is given each frame's motion from the one before with cov_motion.
DriftingWorldFigures drifting_world(CouplingOptions::Mode mode, int seeds, int frames, double omega = 0.0,
                                    int steps_per_frame = 20, double own_scale = 1.0) {
  const Pose T_b_c(so3_exp(Vec3(-M_PI / 2, 0, -M_PI / 2)), Vec3(0.1, 0, 0.05));
  const Vec6 r_sigma = own_scale * (Vec6() << Vec3::Constant(0.004), Vec3::Constant(0.003)).finished();
  const Vec6 w_sigma = (Vec6() << Vec3::Constant(0.003), Vec3::Constant(0.002)).finished();
  const Mat6 R = r_sigma.cwiseAbs2().asDiagonal(), Qw = w_sigma.cwiseAbs2().asDiagonal();
  const double u = 0.5;
  auto truth = [&](Timestamp t) {
    const double s = t * 1e-9;
    if (omega == 0.0) return Pose(Quat::Identity(), Vec3(u * s, 0, 0));
    return Pose(so3_exp(Vec3(0, 0, omega * s)), Vec3(u / omega * std::sin(omega * s), u / omega * (1 - std::cos(omega * s)), 0));
  };
  auto velocity = [&](Timestamp t) { return Vec3(truth(t).q.toRotationMatrix() * Vec3(u, 0, 0)); };
  const ImuSample imu_at_rest{0, Vec3(0, 0, omega), Vec3(0, omega * u, kG)};
  DriftingWorldFigures out;
  int n = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    auto draw = [&](const Vec6& sigma) {
      Vec6 e;
      for (int i = 0; i < 6; ++i) e[i] = sigma[i] * g(rng);
      return e;
    };
    CouplingOptions co;
    co.mode = mode;
    co.T_b_c = T_b_c;
    LooseCoupling coupling(co);
    ErrorStateFilter f{FilterOptions{}};
    NavState x0;
    x0.v = velocity(0);
    f.initialize(x0, prior(), imu_at_rest);
    Pose W(so3_exp(Vec3(0.2, -0.1, 1.0)), Vec3(2, -1, 0.5));  // T_w_vo, the VO world in the filter's
    Mat6 sigma_W = Mat6::Zero();
    Pose z_last;
    Timestamp t = 0;
    for (int k = 0; k < frames; ++k) {
      for (int i = 0; i < steps_per_frame; ++i) {
        ImuSample s = imu_at_rest;
        s.t = t += kStep;
        f.propagate(s);
      }
      if (k > 0) W = W.boxplus(draw(w_sigma)), sigma_W += Qw;
      const Pose T_w_c = truth(t) * T_b_c;
      const Pose z = (W.inverse() * T_w_c).boxplus(draw(r_sigma));
      // What the VO would report: the shared part G Σ_W Gᵀ, the own R, the motion from the last frame.
      Mat6 J1, J2;
      compose_jacobians(W.inverse(), T_w_c, &J1, &J2);
      const Mat6 G = J1 * inverse_jacobian(W);
      PoseMeasurement m;
      m.t_ref = m.t_cur = t;
      m.q = z.q;
      m.p = z.p;
      m.cov = G * sigma_W * G.transpose() + R;
      m.cov_own = R;
      if (k > 0) {
        Mat6 A_inv, B;
        compose_jacobians(z_last.inverse(), z, &A_inv, &B);
        const Mat6 A = A_inv * inverse_jacobian(z_last);
        m.cov_motion = A * R * A.transpose() + B * R * B.transpose() + B * G * Qw * G.transpose() * B.transpose();
      }
      PoseMeasurement rel = m;
      if (k > 0) {
        const Pose T_ab = z_last.inverse() * z;
        rel.t_ref = t - steps_per_frame * kStep;
        rel.q = T_ab.q;
        rel.p = T_ab.p;
        rel.cov = *m.cov_motion;
      }
      z_last = z;
      const EpochReport rep = coupling.apply(f, mode == CouplingOptions::Mode::Relative ? rel : m);
      if (rep.dof != 6) continue;
      Eigen::Matrix<double, 9, 1> e;
      e << truth(t).p - f.state().p, velocity(t) - f.state().v, so3_log(f.state().q.conjugate() * truth(t).q);
      const Mat15 P = f.covariance();
      out.nis += rep.nis;
      out.nees += e.dot(P.topLeftCorner<9, 9>().ldlt().solve(e));
      ++n;
    }
  }
  out.nis /= n;
  out.nees /= n;
  return out;
}

TEST(Coupling, OffsetStepCovarianceInvertsTheMotionsJacobianOnTheOffset) {
  // A drift δo of the VO world's offset between frames a and b moves the motion z_a⁻¹ z_b by N δo; a motion
  // covariance N Σ Nᵀ (the frames' own errors zero) must give back Σ.
  NavState x;
  x.q = so3_exp(Vec3(0.4, -0.2, 1.3));
  x.p = Vec3(1, -2, 0.5);
  const Pose o(so3_exp(Vec3(-0.3, 0.5, 0.2)), Vec3(0.2, 0.1, -0.7));
  const Pose T_a = x.pose().boxplus((Vec6() << -0.3, 0.2, 0.1, 0.05, -0.1, 0.2).finished());
  const Pose z_a = o.inverse() * T_a, z_b = o.inverse() * x.pose();
  std::function<Eigen::VectorXd(const Pose&)> motion = [&](const Pose& o2) -> Eigen::VectorXd {
    return (z_a.inverse() * z_b).boxminus(z_a.inverse() * (o2.inverse() * x.pose()));
  };
  std::function<Pose(const Pose&, const Eigen::VectorXd&)> plus = [](const Pose& p, const Eigen::VectorXd& d) {
    return p.boxplus(d);
  };
  const Eigen::MatrixXd N = test::numeric_jacobian<Pose>(motion, plus, o, 6);
  const Vec6 s_diag = (Vec6() << 0.01, 0.02, 0.015, 0.003, 0.002, 0.004).finished();
  const Mat6 Sigma = s_diag.cwiseAbs2().asDiagonal();
  const LinearMeasurement m =
      relative_pose_measurement(x, StampedPose{0, o.q, o.p}, 0, 21, z_b, Mat6::Identity());
  const Mat6 got = offset_step_covariance(z_a, Mat6::Zero(), z_b, Mat6::Zero(), N * Sigma * N.transpose(),
                                          m.H.block<6, 6>(0, 15));
  EXPECT_LT((got - Sigma).cwiseAbs().maxCoeff(), 1e-9 * Sigma.maxCoeff()) << got;
}

TEST(Coupling, OffsetIsConsistentOnADriftingVoWorldWhereAbsoluteIsNot) {
  const DriftingWorldFigures offset = drifting_world(CouplingOptions::Mode::Offset, 20, 60, 0.3);
  const DriftingWorldFigures absolute = drifting_world(CouplingOptions::Mode::Absolute, 20, 60, 0.3);
  // Measured: offset NIS 5.68, NEES 4.41 (below 9: the IMU is noiseless and the start exact, the filter does not know);
  // absolute NIS 2.0 (its R counts the whole drift every frame) and NEES 84.
  EXPECT_GT(offset.nis, 5.0);
  EXPECT_LT(offset.nis, 7.0);
  EXPECT_LT(offset.nees, 9.0);
  EXPECT_GT(absolute.nees, 3 * 9.0) << "the fixed world takes the drift for the frames' own error";
}

TEST(Coupling, OffsetEqualsRelativeWhenTheFramesHaveNoErrorOfTheirOwn) {
  // Then each frame pins the offset, and the next frame's update is the motion from it: the relative model with
  // the motion's covariance. Frames 1 s apart on a turning body (the 1 Hz worlds, where every frame is a keyframe).
  const DriftingWorldFigures offset = drifting_world(CouplingOptions::Mode::Offset, 5, 30, 0.3, 200, 0.0);
  const DriftingWorldFigures relative = drifting_world(CouplingOptions::Mode::Relative, 5, 30, 0.3, 200, 0.0);
  EXPECT_NEAR(offset.nis, relative.nis, 0.01 * relative.nis);
  EXPECT_NEAR(offset.nees, relative.nees, 0.02 * relative.nees);
}

TEST(Coupling, RelativeUsesClonesAndIgnoresTheVoWorld) {
  MovingRig rig(CouplingOptions::Mode::Relative, Pose(so3_exp(Vec3(0.3, -0.1, 2.0)), Vec3(4, -1, 2)));
  EXPECT_EQ(rig.frame().outcome, EpochReport::Outcome::Coasting);  // first frame: only a clone
  EXPECT_EQ(rig.f.clones().size(), 1u);
  for (int i = 0; i < 10; ++i) {
    const EpochReport r = rig.frame();
    EXPECT_EQ(r.dof, 6);
    EXPECT_EQ(r.outcome, EpochReport::Outcome::Applied);
  }
  EXPECT_LE(rig.f.clones().size(), 2u);
  EXPECT_LT((rig.f.state().v - rig.v).norm(), 0.01);
}

TEST(Coupling, AutoIsRelativeForVisualOdometryAndAbsoluteForFixesAndTheSmoother) {
  using M = CouplingOptions::Mode;
  EXPECT_EQ(CouplingOptions{}.mode, M::Auto);
  std::string why;
  EXPECT_EQ(resolve_coupling_mode(M::Auto, true, false, &why), M::Relative);
  EXPECT_EQ(why, "auto: relative for visual odometry");
  EXPECT_EQ(resolve_coupling_mode(M::Auto, false, false, &why), M::Absolute);
  EXPECT_EQ(why, "auto: absolute for pose fixes");
  EXPECT_EQ(resolve_coupling_mode(M::Auto, true, true), M::Absolute);
  // A configured mode stays what it is, for either source.
  EXPECT_EQ(resolve_coupling_mode(M::Absolute, true, false, &why), M::Absolute);
  EXPECT_EQ(why, "as configured");
  EXPECT_EQ(resolve_coupling_mode(M::Relative, false, false), M::Relative);
  M parsed = M::Absolute;
  EXPECT_TRUE(parse_coupling_mode("auto", &parsed));
  EXPECT_EQ(parsed, M::Auto);
  EXPECT_STREQ(to_string(M::Auto), "auto");
}

TEST(Coupling, AutoAppliesAbsolutePosesAsAbsolute) {
  // LooseCoupling given auto uses each measurement's own model: absolute poses anchor, then update absolutely.
  MovingRig rig(CouplingOptions::Mode::Auto, Pose(so3_exp(Vec3(0.3, -0.1, 2.0)), Vec3(4, -1, 2)));
  rig.frame();
  EXPECT_TRUE(rig.anchored);
  EXPECT_TRUE(rig.f.clones().empty());
  EXPECT_EQ(rig.frame().dof, 6);
  EXPECT_TRUE(rig.f.clones().empty());
}

TEST(Coupling, TheTimeOffsetRuleIsTheCalibrations) {
  // One rule, CameraImuCalibration::IsValid: the coupling reports it under the same key.
  std::string calibration_why, coupling_why;
  CameraImuCalibration calibration;
  CouplingOptions coupling;
  calibration.td_s = coupling.td_s = 1.0;
  EXPECT_TRUE(calibration.IsValid(&calibration_why)) << calibration_why;
  EXPECT_TRUE(coupling.IsValid(&coupling_why)) << coupling_why;
  calibration.td_s = coupling.td_s = -1.5;
  EXPECT_FALSE(calibration.IsValid(&calibration_why));
  EXPECT_FALSE(coupling.IsValid(&coupling_why));
  EXPECT_EQ(calibration_why, "td_s: expected a number in [-1, 1], got -1.5");
  EXPECT_EQ(coupling_why, calibration_why);
  coupling.td_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(coupling.IsValid(&coupling_why));
  EXPECT_EQ(coupling_why, "td_s: expected a number in [-1, 1], got nan (values must be finite)");
}

TEST(Coupling, PoseFixesAreAbsoluteWithDiagonalCovariance) {
  const std::vector<StampedPose> poses = {{100, Quat::Identity(), Vec3(1, 2, 3)}, {200, Quat(0, 1, 0, 0), Vec3::Zero()}};
  const auto m = pose_fixes(poses, 0.02, 0.01);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_TRUE(m[0].is_absolute());
  EXPECT_EQ(m[1].t_cur, 200);
  EXPECT_EQ(m[0].p, Vec3(1, 2, 3));
  EXPECT_TRUE(m[1].q.isApprox(Quat(0, 1, 0, 0)));
  Vec6 var;
  var << 4e-4, 4e-4, 4e-4, 1e-4, 1e-4, 1e-4;
  EXPECT_TRUE(m[1].cov.isApprox(Mat6(var.asDiagonal())));
}

}  // namespace
}  // namespace vinav

namespace vinav {
namespace {

// The start gauge of relative coupling: position and world heading pinned, the tilt left as it was.
TEST(Coupling, StartGaugePinsPositionAndHeadingAndKeepsTheTilt) {
  ImuNoiseParams imu;
  const double tilt = 5.0 * M_PI / 180.0;
  Mat15 P0 = initial_covariance(0.01, 0.3, tilt, imu);
  const Quat q(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 1.0).normalized()));  // tilted and turned
  fix_start_gauge(q, &P0);
  const Mat3 R = q.toRotationMatrix();
  const Mat3 world = R * P0.block<3, 3>(6, 6) * R.transpose();  // attitude covariance in W
  EXPECT_NEAR(world(2, 2), 1e-8, 1e-15) << "heading";
  EXPECT_NEAR(world(0, 0), tilt * tilt, 1e-12);
  EXPECT_NEAR(world(1, 1), tilt * tilt, 1e-12);
  EXPECT_NEAR(world(0, 2), 0.0, 1e-15);
  EXPECT_NEAR((P0.block<3, 3>(0, 0) - Mat3::Identity() * 1e-8).norm(), 0.0, 1e-15) << "position";
  EXPECT_NEAR(P0(3, 3), 0.09, 1e-12) << "velocity untouched";
  const double cross = P0.block<3, 12>(0, 3).norm();
  EXPECT_EQ(cross, 0.0) << "no cross terms";
  Eigen::SelfAdjointEigenSolver<Mat15> eig(P0);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "positive definite";
}

// A reference start: v and biases from the row nearest to x0.t, pose and stamp kept; nothing when none is near.
TEST(Coupling, StartTakesVelocityAndBiasesFromTheNearestStateRow) {
  std::vector<StateRecord> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[i].t = 1'000'000'000 + i * 50'000'000;
    rows[i].p = Vec3::Constant(100.0 + i);
    rows[i].v = Vec3(i, 2.0 * i, 3.0);
    rows[i].bg = Vec3::Constant(0.001 * (i + 1));
    rows[i].ba = Vec3::Constant(0.01 * (i + 1));
  }
  NavState x0;
  x0.t = 1'049'000'000;  // 1 ms before row 1
  x0.p = Vec3(1, 2, 3);
  ASSERT_TRUE(take_velocity_and_biases(rows, 2'000'000, &x0));
  EXPECT_EQ(x0.v, rows[1].v);
  EXPECT_EQ(x0.bg, rows[1].bg);
  EXPECT_EQ(x0.ba, rows[1].ba);
  EXPECT_EQ(x0.p, Vec3(1, 2, 3)) << "the pose is the caller's";
  EXPECT_EQ(x0.t, 1'049'000'000);

  NavState far;
  far.t = 1'025'000'000;  // 25 ms from both neighbours
  EXPECT_FALSE(take_velocity_and_biases(rows, 2'000'000, &far));
  EXPECT_EQ(far.v, Vec3::Zero()) << "untouched";
  EXPECT_EQ(far.ba, Vec3::Zero());
}

}  // namespace
}  // namespace vinav
