// The one geometry kernel of vinav: SO(3)/SE(3) Exp/Log, Jacobians, box-plus/minus, slerp.
//
// Perturbation convention, everywhere (DESIGN.md "Perturbations"):
//   R = R̂ · Exp(dθ)   (rotation error in the local frame),   p = p̂ + dp   (position error in the parent frame),
// so a pose error is the 6-vector [dp; dθ] and Pose::boxplus / boxminus satisfy
//   a.boxplus(b.boxminus(a)) == b  and  a.boxplus(d).boxminus(a) == d.
// Quaternions are Hamilton (Eigen::Quaterniond), TUM files store them as x y z w.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vinav {

inline constexpr double kTwoPi = 6.283185307179586;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Quat = Eigen::Quaterniond;

/// [v]x, the cross-product matrix.
Mat3 skew(const Vec3& v);
/// Rotation vector -> unit quaternion (exact, small-angle series near 0).
Quat so3_exp(const Vec3& phi);
/// Unit quaternion -> rotation vector with angle in [0, π].
Vec3 so3_log(const Quat& q);
Mat3 so3_exp_matrix(const Vec3& phi);
Vec3 so3_log_matrix(const Mat3& R);
/// Right Jacobian Jr(φ): Exp(φ + dφ) ≈ Exp(φ) Exp(Jr(φ) dφ).
Mat3 so3_right_jacobian(const Vec3& phi);
Mat3 so3_right_jacobian_inverse(const Vec3& phi);
/// Left Jacobian Jl(φ) = Jr(-φ).
Mat3 so3_left_jacobian(const Vec3& phi);
/// Angle (rad) of the rotation between two orientations.
double rotation_angle(const Quat& a, const Quat& b);

/// A rigid transform T_a_b: x_a = q * x_b + p.
struct Pose {
  Quat q = Quat::Identity();
  Vec3 p = Vec3::Zero();

  Pose() = default;
  Pose(const Quat& q_in, const Vec3& p_in) : q(q_in.normalized()), p(p_in) {}
  static Pose from_matrix(const Eigen::Matrix4d& T);
  Eigen::Matrix4d matrix() const;
  Pose inverse() const;
  Pose operator*(const Pose& other) const;
  Vec3 operator*(const Vec3& x) const { return q * x + p; }
  /// Apply an error [dp; dθ]: p + dp, q · Exp(dθ).
  Pose boxplus(const Vec6& d) const;
  /// The error [dp; dθ] that takes *this to other: other = this->boxplus(result).
  Vec6 boxminus(const Pose& other) const;
};

/// First-order error Jacobians of [dp; dθ] through pose algebra.
/// T_a_c = T_a_b · T_b_c: δT_a_c = J_ab δT_a_b + J_bc δT_b_c with
///   J_ab = [I, −R_a_b [p_b_c]×; 0, R_b_cᵀ],  J_bc = [R_a_b, 0; 0, I].
void compose_jacobians(const Pose& T_a_b, const Pose& T_b_c, Mat6* J_ab, Mat6* J_bc);
/// T_b_a = T_a_b⁻¹: δT_b_a = J δT_a_b with J = [−R_a_bᵀ, −[R_a_bᵀ p_a_b]×; 0, −R_a_b].
Mat6 inverse_jacobian(const Pose& T_a_b);
/// First-order covariances of [dp; dθ] through pose algebra (errors of the operands independent), with the
/// Jacobians above: T_a_c = T_a_b · T_b_c: Σ = J_ab Σ_ab J_abᵀ + J_bc Σ_bc J_bcᵀ.
Mat6 compose_covariance(const Pose& T_a_b, const Mat6& cov_a_b, const Pose& T_b_c, const Mat6& cov_b_c);
/// T_b_a = T_a_b⁻¹: Σ = J Σ_ab Jᵀ with J = inverse_jacobian(T_a_b).
Mat6 inverse_covariance(const Pose& T_a_b, const Mat6& cov_a_b);

/// Spherical interpolation of orientation and linear interpolation of position, s in [0, 1].
Pose interpolate(const Pose& a, const Pose& b, double s);

}  // namespace vinav
