// SO(3)/SE(3) kernel: see geometry.h for the perturbation convention.
#include "vinav/sensors/geometry.h"

#include <cmath>

namespace vinav {
namespace {
constexpr double kSmallAngle = 1e-8;
}

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Quat so3_exp(const Vec3& phi) {
  const double theta = phi.norm();
  if (theta < kSmallAngle) {
    // Second-order series keeps the quaternion unit to machine precision.
    Quat q(1.0 - theta * theta / 8.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  const double half = 0.5 * theta;
  const Vec3 axis = phi / theta;
  const double s = std::sin(half);
  return Quat(std::cos(half), s * axis.x(), s * axis.y(), s * axis.z());
}

Vec3 so3_log(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // shortest rotation: angle in [0, π]
  const Vec3 v = q.vec();
  const double n = v.norm();
  if (n < kSmallAngle) return 2.0 * v / q.w();
  const double theta = 2.0 * std::atan2(n, q.w());
  return theta * v / n;
}

Mat3 so3_exp_matrix(const Vec3& phi) { return so3_exp(phi).toRotationMatrix(); }
Vec3 so3_log_matrix(const Mat3& R) { return so3_log(Quat(R)); }

Mat3 so3_right_jacobian(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = skew(phi);
  if (theta < 1e-5) return Mat3::Identity() - 0.5 * K + K * K / 6.0;
  const double t2 = theta * theta;
  return Mat3::Identity() - (1.0 - std::cos(theta)) / t2 * K + (theta - std::sin(theta)) / (t2 * theta) * K * K;
}

Mat3 so3_right_jacobian_inverse(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = skew(phi);
  if (theta < 1e-5) return Mat3::Identity() + 0.5 * K + K * K / 12.0;
  const double t2 = theta * theta;
  const double c = 1.0 / t2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Mat3::Identity() + 0.5 * K + c * K * K;
}

Mat3 so3_left_jacobian(const Vec3& phi) { return so3_right_jacobian(-phi); }

double rotation_angle(const Quat& a, const Quat& b) { return so3_log(a.conjugate() * b).norm(); }

Pose Pose::from_matrix(const Eigen::Matrix4d& T) {
  return Pose(Quat(Mat3(T.topLeftCorner<3, 3>())), T.topRightCorner<3, 1>());
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = q.toRotationMatrix();
  T.topRightCorner<3, 1>() = p;
  return T;
}

Pose Pose::inverse() const {
  const Quat qi = q.conjugate();
  return Pose(qi, -(qi * p));
}

Pose Pose::operator*(const Pose& o) const { return Pose(q * o.q, q * o.p + p); }

Pose Pose::boxplus(const Vec6& d) const { return Pose(q * so3_exp(d.tail<3>()), p + d.head<3>()); }

Vec6 Pose::boxminus(const Pose& other) const {
  Vec6 d;
  d.head<3>() = other.p - p;
  d.tail<3>() = so3_log(q.conjugate() * other.q);
  return d;
}

void compose_jacobians(const Pose& T_ab, const Pose& T_bc, Mat6* J_ab, Mat6* J_bc) {
  const Mat3 R_ab = T_ab.q.toRotationMatrix();
  J_ab->setIdentity();
  J_bc->setIdentity();
  J_ab->topRightCorner<3, 3>() = -R_ab * skew(T_bc.p);
  J_ab->bottomRightCorner<3, 3>() = T_bc.q.toRotationMatrix().transpose();
  J_bc->topLeftCorner<3, 3>() = R_ab;
}

Mat6 inverse_jacobian(const Pose& T_ab) {
  const Mat3 R_ab = T_ab.q.toRotationMatrix();
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = -R_ab.transpose();
  J.topRightCorner<3, 3>() = -skew(R_ab.transpose() * T_ab.p);
  J.bottomRightCorner<3, 3>() = -R_ab;
  return J;
}

Mat6 compose_covariance(const Pose& T_ab, const Mat6& cov_ab, const Pose& T_bc, const Mat6& cov_bc) {
  Mat6 J_ab, J_bc;
  compose_jacobians(T_ab, T_bc, &J_ab, &J_bc);
  Mat6 cov = J_ab * cov_ab * J_ab.transpose() + J_bc * cov_bc * J_bc.transpose();
  return 0.5 * (cov + cov.transpose());
}

Mat6 inverse_covariance(const Pose& T_ab, const Mat6& cov_ab) {
  const Mat6 J = inverse_jacobian(T_ab);
  Mat6 cov = J * cov_ab * J.transpose();
  return 0.5 * (cov + cov.transpose());
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  return Pose(a.q.slerp(s, b.q), (1.0 - s) * a.p + s * b.p);
}

}  // namespace vinav
