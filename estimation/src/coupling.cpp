// Loose coupling: absolute and relative pose models, camera-to-body conversion, anchoring and clones.
#include "vinav/estimation/coupling.h"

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
                                                             {CouplingOptions::Mode::Relative, "relative"}};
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
  if (!m.is_absolute()) {
    // Chain VO motion onto the last absolute camera pose; without one, the chain (and the anchor) restarts.
    if (have_last_ && std::llabs(last_t_ - m.t_ref) <= 1000) {
      T_vo_c = last_T_vo_c_ * to_pose(m);
      cov = last_cov_ + m.cov;  // first-order, ignores the rotation of the relative covariance
    } else {
      failed_since_anchor_ = true;
      T_vo_c = to_pose(m);
    }
  }
  have_last_ = true;
  last_t_ = m.t_cur;
  last_T_vo_c_ = T_vo_c;
  last_cov_ = cov;
  return apply_absolute(f, T_vo_c, cov, anchored);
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
  return f.update(absolute_pose_measurement(f.state(), f.error_dim(), T_w_b, cov_b));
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
    rep = f.update(relative_pose_measurement(f.state(), f.clones()[ci], ci, f.error_dim(), T_bb, cov_b));
    f.remove_clones_before(t_ref_imu);
  }
  f.add_clone();
  return rep;
}

}  // namespace vinav
