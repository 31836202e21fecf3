// Loose coupling: absolute and relative pose models, camera-to-body conversion, anchoring and clones.
#include "vinav/estimation/coupling.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/geometry.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {

LinearMeasurement absolute_pose_measurement(const NavState& x, int n, const Pose& T_w_b, const Mat6& cov) {
  LinearMeasurement m;
  m.r = x.pose().boxminus(T_w_b);
  m.H = Eigen::MatrixXd::Zero(6, n);
  m.H.block<3, 3>(0, kDp).setIdentity();
  m.H.block<3, 3>(3, kPhi).setIdentity();
  m.R = cov;
  return m;
}

LinearMeasurement relative_pose_measurement(const NavState& x, const StampedPose& clone, int ci, int n,
                                            const Pose& T_bb, const Mat6& cov) {
  const Pose pred = to_pose(clone).inverse() * x.pose();
  const Mat3 Rc = clone.q.toRotationMatrix();
  const Mat3 Rrel = pred.q.toRotationMatrix();
  const int c = 15 + 6 * ci;
  LinearMeasurement m;
  m.r = pred.boxminus(T_bb);
  m.H = Eigen::MatrixXd::Zero(6, n);
  m.H.block<3, 3>(0, kDp) = Rc.transpose();
  m.H.block<3, 3>(0, c) = -Rc.transpose();
  m.H.block<3, 3>(0, c + 3) = skew(pred.p);
  m.H.block<3, 3>(3, kPhi).setIdentity();
  m.H.block<3, 3>(3, c + 3) = -Rrel.transpose();
  m.R = cov;
  return m;
}

LinearMeasurement zero_velocity_measurement(const NavState& x, int n, double sigma) {
  LinearMeasurement m;
  m.r = -x.v;
  m.H = Eigen::MatrixXd::Zero(3, n);
  m.H.block<3, 3>(0, kDv).setIdentity();
  m.R = Eigen::MatrixXd::Identity(3, 3) * sigma * sigma;
  return m;
}

LinearMeasurement ground_vehicle_measurement(const NavState& x, int n, double sigma) {
  // v_b = R_w_bᵀ v. With v = v̂ + δv and R_w_b = R̂ Exp(φ): v_b ≈ v̂_b + [v̂_b]× φ + R̂ᵀ δv.
  const Mat3 Rt = x.q.toRotationMatrix().transpose();
  const Vec3 v_b = Rt * x.v;
  LinearMeasurement m;
  m.r = -v_b.tail<2>();
  m.H = Eigen::MatrixXd::Zero(2, n);
  m.H.block<2, 3>(0, kDv) = Rt.bottomRows<2>();
  m.H.block<2, 3>(0, kPhi) = skew(v_b).bottomRows<2>();
  m.R = Eigen::MatrixXd::Identity(2, 2) * sigma * sigma;
  return m;
}

void motion_between(const Pose& T_a, const Mat6& cov_a, const Pose& T_b, const Mat6& cov_b, Pose* T_ab, Mat6* cov_ab) {
  *T_ab = T_a.inverse() * T_b;
  *cov_ab = cov_a + cov_b;
}

void camera_to_body_absolute(const Pose& T_w_c, const Mat6& cov_c, const Pose& T_b_c, Pose* T_w_b, Mat6* cov_b) {
  const Pose T_c_b = T_b_c.inverse();
  *T_w_b = T_w_c * T_c_b;
  *cov_b = compose_covariance(T_w_c, cov_c, T_c_b, Mat6::Zero());  // the calibration taken as exact
}

void camera_to_body_relative(const Pose& T_cc, const Mat6& cov_c, const Pose& T_b_c, Pose* T_bb, Mat6* cov_b) {
  const Pose T_c_b = T_b_c.inverse();
  *T_bb = T_b_c * T_cc * T_c_b;
  const Mat6 cov_b_c = compose_covariance(T_b_c, Mat6::Zero(), T_cc, cov_c);  // T_b_c · T_cc, T_b_c exact
  *cov_b = compose_covariance(T_b_c * T_cc, cov_b_c, T_c_b, Mat6::Zero());
}

bool CouplingOptions::IsValid(std::string* error) const {
  // T_b_c and td_s are the calibration's: its IsValid holds their rule.
  return FieldCheck(error).member("", CameraImuCalibration{T_b_c, td_s}).ok();
}

namespace {
constexpr EnumName<CouplingOptions::Mode> kCouplingNames[] = {{CouplingOptions::Mode::Auto, "auto"},
                                                             {CouplingOptions::Mode::Absolute, "absolute"},
                                                             {CouplingOptions::Mode::Relative, "relative"},
                                                             {CouplingOptions::Mode::Offset, "offset"}};
}  // namespace

bool parse_coupling_mode(const std::string& text, CouplingOptions::Mode* mode) {
  return parse_enum_name(kCouplingNames, text, mode);
}

const char* to_string(CouplingOptions::Mode mode) { return enum_to_name(kCouplingNames, mode); }

std::vector<std::string> coupling_mode_names() { return enum_value_names(kCouplingNames); }

CouplingOptions::Mode resolve_coupling_mode(CouplingOptions::Mode mode, bool visual_odometry, bool smooth,
                                            std::string* why) {
  using M = CouplingOptions::Mode;
  auto say = [&](const char* text) {
    if (why) *why = text;
  };
  if (mode != M::Auto) {
    say("as configured");
    return mode;
  }
  if (!visual_odometry) {
    say("auto: absolute for pose fixes");
    return M::Absolute;
  }
  if (smooth) {
    say("auto: absolute for visual odometry, as the RTS smoother needs");
    return M::Absolute;
  }
  say("auto: relative for visual odometry");
  return M::Relative;
}

std::vector<PoseMeasurement> pose_fixes(const std::vector<StampedPose>& poses, double sigma_m, double sigma_rad) {
  std::vector<PoseMeasurement> out;
  out.reserve(poses.size());
  Vec6 var;
  var << Vec3::Constant(sigma_m * sigma_m), Vec3::Constant(sigma_rad * sigma_rad);
  for (const StampedPose& p : poses) {
    PoseMeasurement m;
    m.t_ref = m.t_cur = p.t;
    m.q = p.q;
    m.p = p.p;
    m.cov = var.asDiagonal();
    out.push_back(m);
  }
  return out;
}

Timestamp LooseCoupling::imu_stamp(const PoseMeasurement& m) const {
  return m.t_cur + static_cast<Timestamp>(std::llround(options_.td_s * 1e9));
}

EpochReport LooseCoupling::apply(ErrorStateFilter& f, const PoseMeasurement& m, bool* anchored) {
  if (anchored) *anchored = false;
  if (!m.ok()) {
    failed_since_anchor_ = true;
    have_last_ = false;
    return f.coast();
  }
  if (m.new_segment) {
    new_segment_ = true;
    have_last_ = false;  // no motion across the restart
  }
  if (options_.mode == CouplingOptions::Mode::Relative ||
      (options_.mode == CouplingOptions::Mode::Auto && !m.is_absolute()))
    return apply_relative(f, m);
  Pose T_vo_c = to_pose(m);
  Mat6 cov = m.cov;
  Mat6 cov_own = m.cov_own.value_or(m.cov);
  if (!m.is_absolute()) {
    // Chain VO motion onto the last absolute camera pose; without one, the chain (and the anchor) restarts.
    cov_own = m.cov;  // the motion's error is the new part
    if (have_last_ && std::llabs(last_t_ - m.t_ref) <= 1000) {
      T_vo_c = last_T_vo_c_ * to_pose(m);
      cov = last_cov_ + m.cov;  // first-order, ignores the rotation of the relative covariance
    } else {
      failed_since_anchor_ = true;
      new_segment_ = new_segment_ || options_.mode == CouplingOptions::Mode::Offset;
      T_vo_c = to_pose(m);
    }
  }
  have_last_ = true;
  last_t_ = m.t_cur;
  last_T_vo_c_ = T_vo_c;
  last_cov_ = cov;
  if (options_.mode == CouplingOptions::Mode::Offset)
    return apply_offset(f, T_vo_c, cov_own, m.is_absolute() ? m.cov_motion : m.cov, anchored);
  return apply_absolute(f, T_vo_c, cov, anchored);
}

namespace {
/// The positive semi-definite part of a symmetric matrix (negative eigenvalues set to zero).
Mat6 positive_part(const Mat6& A) {
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(0.5 * (A + A.transpose()));
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
}
}  // namespace

Mat6 offset_step_covariance(const Pose& T_a, const Mat6& own_a, const Pose& T_b, const Mat6& own_b,
                            const Mat6& cov_ab, const Mat6& G_b) {
  Mat6 J_inv_a, J_b;
  compose_jacobians(T_a.inverse(), T_b, &J_inv_a, &J_b);
  const Mat6 J_a = J_inv_a * inverse_jacobian(T_a);
  const Mat6 shared = cov_ab - J_a * own_a * J_a.transpose() - J_b * own_b * J_b.transpose();
  const Mat6 M_inv = (J_b * G_b).inverse();
  return positive_part(M_inv * shared * M_inv.transpose());
}

EpochReport LooseCoupling::apply_offset(ErrorStateFilter& f, const Pose& T_vo_c, const Mat6& own_c,
                                        const std::optional<Mat6>& cov_motion_c, bool* anchored) {
  Pose T_vo_b;
  Mat6 own_b;
  camera_to_body_absolute(T_vo_c, own_c, options_.T_b_c, &T_vo_b, &own_b);
  if (!have_anchor_ || new_segment_ || f.clones().empty()) {
    // The VO world's offset T_w_vo = T_w_b · T_vo_b⁻¹: tied to the current pose, plus this frame's own error. A
    // failure does not move it (the VO goes on in its world); a new segment is a new world, a new offset.
    const EpochReport rep = f.coast();
    f.remove_clones_before(f.time() + 1);
    const Pose T_b_vo = T_vo_b.inverse();
    Mat6 J_pose, J_inv;
    compose_jacobians(f.state().pose(), T_b_vo, &J_pose, &J_inv);
    const Mat6 J_meas = J_inv * inverse_jacobian(T_vo_b);
    T_w_vo_ = f.state().pose() * T_b_vo;
    f.add_clone(T_w_vo_, J_pose, J_meas * own_b * J_meas.transpose());
    offset_last_T_vo_b_ = T_vo_b;
    offset_last_own_ = own_b;
    if (have_anchor_) ++reanchors_;
    have_anchor_ = true;
    new_segment_ = false;
    failed_since_anchor_ = false;
    if (anchored) *anchored = true;
    return rep;
  }
  const int n = f.error_dim();
  const MeasurementModel h = [&](const NavState& x, const std::vector<StampedPose>& clones) {
    return relative_pose_measurement(x, clones[0], 0, n, T_vo_b, own_b);
  };
  const LinearMeasurement m = h(f.state(), f.clones());
  if (cov_motion_c) {
    // The offset's random walk from the last good frame to this one: how far the shared error moved, the motion's
    // covariance without both frames' own. Without a motion covariance (pose fixes) the offset stays as it is.
    const Pose T_cc = options_.T_b_c.inverse() * (offset_last_T_vo_b_.inverse() * T_vo_b) * options_.T_b_c;
    Pose T_ab;
    Mat6 cov_motion_b;
    camera_to_body_relative(T_cc, *cov_motion_c, options_.T_b_c, &T_ab, &cov_motion_b);
    f.add_clone_noise(0, offset_step_covariance(offset_last_T_vo_b_, offset_last_own_, T_vo_b, own_b, cov_motion_b,
                                                m.H.block<6, 6>(0, 15)));
  }
  offset_last_T_vo_b_ = T_vo_b;
  offset_last_own_ = own_b;
  const EpochReport rep = f.update(m, h);
  T_w_vo_ = to_pose(f.clones()[0]);
  return rep;
}

EpochReport LooseCoupling::apply_absolute(ErrorStateFilter& f, const Pose& T_vo_c, const Mat6& cov_c,
                                          bool* anchored) {
  if (!options_.world_is_filter_world &&
      (!have_anchor_ || new_segment_ || (options_.reanchor_after_failure && failed_since_anchor_))) {
    // Anchor: the VO world is placed so that this frame coincides with the filter's camera pose.
    T_w_vo_ = f.state().pose() * options_.T_b_c * T_vo_c.inverse();
    if (have_anchor_) ++reanchors_;
    have_anchor_ = true;
    failed_since_anchor_ = false;
    new_segment_ = false;
    if (anchored) *anchored = true;
    return f.coast();
  }
  Pose T_w_c = options_.world_is_filter_world ? T_vo_c : T_w_vo_ * T_vo_c;
  // Into W through the anchor T_w_vo, taken as exact (the position block rotates; the rotation error is local).
  const Mat6 cov_w = options_.world_is_filter_world ? cov_c : compose_covariance(T_w_vo_, Mat6::Zero(), T_vo_c, cov_c);
  Pose T_w_b;
  Mat6 cov_b;
  camera_to_body_absolute(T_w_c, cov_w, options_.T_b_c, &T_w_b, &cov_b);
  const int n = f.error_dim();
  const MeasurementModel h = [&](const NavState& x, const std::vector<StampedPose>&) {
    return absolute_pose_measurement(x, n, T_w_b, cov_b);
  };
  return f.update(h(f.state(), f.clones()), h);
}

EpochReport LooseCoupling::apply_relative(ErrorStateFilter& f, const PoseMeasurement& m) {
  const Timestamp td = imu_stamp(m) - m.t_cur;
  Pose T_cc;
  Mat6 cov_c;
  Timestamp t_ref_imu;
  if (m.is_absolute()) {
    // Consecutive absolute poses become a relative motion (first-order covariance: sum of both).
    if (!have_last_) {
      have_last_ = true;
      last_t_ = m.t_cur;
      last_T_vo_c_ = to_pose(m);
      last_cov_ = m.cov;
      EpochReport rep = f.coast();
      f.add_clone();
      return rep;
    }
    motion_between(last_T_vo_c_, last_cov_, to_pose(m), m.cov, &T_cc, &cov_c);
    t_ref_imu = last_t_ + td;
    last_t_ = m.t_cur;
    last_T_vo_c_ = to_pose(m);
    last_cov_ = m.cov;
  } else {
    T_cc = to_pose(m);
    cov_c = m.cov;
    t_ref_imu = m.t_ref + td;
  }
  const int ci = f.find_clone(t_ref_imu);
  EpochReport rep;
  if (ci < 0) {
    rep = f.coast();  // no clone at the reference frame (first frame, or after a failure)
  } else {
    Pose T_bb;
    Mat6 cov_b;
    camera_to_body_relative(T_cc, cov_c, options_.T_b_c, &T_bb, &cov_b);
    const int n = f.error_dim();
    const MeasurementModel h = [&](const NavState& x, const std::vector<StampedPose>& clones) {
      return relative_pose_measurement(x, clones[ci], ci, n, T_bb, cov_b);
    };
    rep = f.update(h(f.state(), f.clones()), h);
    f.remove_clones_before(t_ref_imu);
  }
  f.add_clone();
  return rep;
}

}  // namespace vinav
