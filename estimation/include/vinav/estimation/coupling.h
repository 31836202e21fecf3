// Loose visual-inertial coupling: pose measurement models (absolute, relative by clone, zero velocity) and the
// bookkeeping that turns PoseMeasurements (camera frame, camera clock) into filter epochs (DESIGN.md "Loose coupling").
//
// Residual convention of every model: r = h(x̂) ⊟ z in the vinav sense (z = h(x̂) ⊞ r), so r ≈ H δx + noise.
//   absolute:  z = T_w_b = T_w_vo · T_vo_c · T_c_b;  r = [p_z − p̂; Log(R̂ᵀ R_z)];  H = [I 0 0 0 0; 0 0 I 0 0]
//   relative:  z = T_bref_bcur = T_b_c · T_cref_ccur · T_c_b, predicted T̂_clone⁻¹ T̂;
//              H_p = [R̂_cᵀ on δp, −R̂_cᵀ on the clone δp, [p̂_rel]× on the clone φ],
//              H_θ = [I on φ, −R̂_relᵀ on the clone φ]
//   offset:    z = T_vo_b = T_vo_c · T_c_b, predicted T̂_w_vo⁻¹ T̂ with the VO world's offset T_w_vo a clone that
//              drifts (the relative model with that clone; its random walk between frames is their motion's
//              covariance without their own errors, R the frame's own, PoseMeasurement::cov_own / cov_motion)
//   zero velocity: z = 0 = v;  r = −v̂;  H = [0 I 0 0 0].
#pragma once

#include <vector>

#include <string>

#include "vinav/estimation/filter.h"
#include "vinav/sensors/types.h"

namespace vinav {

LinearMeasurement absolute_pose_measurement(const NavState& x, int error_dim, const Pose& T_w_b, const Mat6& cov);
LinearMeasurement relative_pose_measurement(const NavState& x, const StampedPose& clone, int clone_index,
                                            int error_dim, const Pose& T_bref_bcur, const Mat6& cov);
LinearMeasurement zero_velocity_measurement(const NavState& x, int error_dim, double sigma_mps);
/// A wheeled robot's motion constraint (non-holonomic): the body B (x forward, y left, z up; B on the drive axle)
/// moves neither sideways nor up in its own frame. z = 0 for [v_b.y, v_b.z], v_b = R_w_bᵀ v; σ per component.
LinearMeasurement ground_vehicle_measurement(const NavState& x, int error_dim, double sigma_mps);

/// The motion T_a_b = T_a⁻¹ T_b between two absolute poses of one VO world, with the first-order covariance of a
/// relative measurement made from them: the sum of theirs (their correlation through shared keyframes ignored).
void motion_between(const Pose& T_a, const Mat6& cov_a, const Pose& T_b, const Mat6& cov_b, Pose* T_ab, Mat6* cov_ab);

/// T_w_b = T_w_c · T_b_c⁻¹ and its [dp; dθ] covariance from that of T_w_c.
void camera_to_body_absolute(const Pose& T_w_c, const Mat6& cov_c, const Pose& T_b_c, Pose* T_w_b, Mat6* cov_b);
/// T_bref_bcur = T_b_c · T_cref_ccur · T_b_c⁻¹ and its covariance.
void camera_to_body_relative(const Pose& T_cref_ccur, const Mat6& cov_c, const Pose& T_b_c, Pose* T_bb,
                             Mat6* cov_b);

struct CouplingOptions {
  /// Auto: relative for visual odometry (its consecutive absolute errors share a keyframe's, which an absolute
  /// model takes as white noise; README "Visual odometry fused with the IMU"), absolute for pose fixes and for the
  /// RTS smoother (it carries no clones). resolve_coupling_mode turns it into one of the other two; LooseCoupling
  /// given Auto uses the model of each measurement's own kind (absolute or relative).
  ///
  /// Offset: absolute poses against a VO world whose offset T_w_vo is a filter state (a clone) that drifts: each
  /// frame's own error (PoseMeasurement::cov_own) is the measurement noise, the change of the rest (the keyframes'
  /// errors, which the frames on them share) from one frame to the next the offset's random walk. Neither takes a
  /// shared error as white.
  enum class Mode { Absolute, Relative, Auto, Offset };
  Mode mode = Mode::Auto;
  Pose T_b_c;                        ///< camera in body (identity for body-frame fixes)
  double td_s = 0.0;                 ///< t_imu = t_cam + td
  bool world_is_filter_world = false;  ///< true for fixes already in W (no anchoring); false for VO (anchored)
  bool reanchor_after_failure = true;  ///< absolute: re-anchor T_w_vo at the first good frame after a failure
  bool IsValid(std::string* error) const;
};
bool parse_coupling_mode(const std::string& text, CouplingOptions::Mode* mode);
const char* to_string(CouplingOptions::Mode mode);  ///< "auto" | "absolute" | "relative"
/// The modes' names, from the one table parse_coupling_mode and to_string use.
std::vector<std::string> coupling_mode_names();
/// Whether a coupling keeps clones in the filter's state (relative, offset): the filter's world is then the one it
/// starts in (fix_start_gauge), and the RTS smoother, which carries no clones, cannot take it.
inline bool coupling_uses_clones(CouplingOptions::Mode mode) {
  return mode == CouplingOptions::Mode::Relative || mode == CouplingOptions::Mode::Offset;
}
/// The model a run uses: `mode` unless Auto; Auto is relative for visual odometry without the RTS smoother, else
/// absolute. *why (optional) gets the reason, for the run's log.
CouplingOptions::Mode resolve_coupling_mode(CouplingOptions::Mode mode, bool visual_odometry, bool smooth,
                                            std::string* why = nullptr);

/// Absolute pose fixes T_w_b (t_ref = t_cur = the pose's stamp) with σ per axis on position (m) and rotation (rad).
std::vector<PoseMeasurement> pose_fixes(const std::vector<StampedPose>& poses, double sigma_m, double sigma_rad);

/// Turns PoseMeasurements into epochs. Call apply() with the filter propagated to imu_stamp(m).
class LooseCoupling {
 public:
  explicit LooseCoupling(CouplingOptions options) : options_(options) {}
  /// The stamp of a measurement on the IMU clock (t_cur + td).
  Timestamp imu_stamp(const PoseMeasurement& m) const;
  /// Applies one measurement at filter.time(): an update, an anchoring, or a coasting epoch (failed frame,
  /// no reference clone). `anchored` is set when the epoch only (re-)anchored the VO world.
  EpochReport apply(ErrorStateFilter& filter, const PoseMeasurement& m, bool* anchored = nullptr);
  int reanchors() const { return reanchors_; }
  const Pose& T_w_vo() const { return T_w_vo_; }

 private:
  EpochReport apply_absolute(ErrorStateFilter& f, const Pose& T_vo_c, const Mat6& cov, bool* anchored);
  EpochReport apply_relative(ErrorStateFilter& f, const PoseMeasurement& m);
  EpochReport apply_offset(ErrorStateFilter& f, const Pose& T_vo_c, const Mat6& cov_own,
                           const std::optional<Mat6>& cov_motion, bool* anchored);

  CouplingOptions options_;
  Pose T_w_vo_;
  bool have_anchor_ = false;
  bool failed_since_anchor_ = false;
  bool new_segment_ = false;  // the VO restarted: its world is a new one, re-anchor whatever the option says
  int reanchors_ = 0;
  // Last absolute camera pose in the VO world (chaining relative VO output for absolute coupling).
  bool have_last_ = false;
  Timestamp last_t_ = 0;
  Pose last_T_vo_c_;
  Mat6 last_cov_ = Mat6::Identity();
  // Offset coupling: the last good body pose in the VO world with its own covariance.
  Pose offset_last_T_vo_b_;
  Mat6 offset_last_own_ = Mat6::Zero();
};

/// The random walk of the offset clone between two frames a, b of one VO world (body poses T_a, T_b, own covariances
/// own_a, own_b; cov_ab the covariance of their motion T_a⁻¹ T_b): the motion's covariance without the two frames' own
/// errors is that of J_b G (δo_b − δo_a), J_b the motion's Jacobian on T_b and G = G_b the measurement's on the
/// clone (an offset moved alike at a and b cancels in the motion).
Mat6 offset_step_covariance(const Pose& T_a, const Mat6& own_a, const Pose& T_b, const Mat6& own_b,
                            const Mat6& cov_ab, const Mat6& G_b);

}  // namespace vinav
