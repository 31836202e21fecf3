// Gauss-Newton covariance of rigid fits in the [dp; dθ] convention.
#include "vinav/frontend/pose_covariance.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "vinav/sensors/geometry.h"

namespace vinav {

double point_sigma(const Eigen::Vector3d& x_c, const CameraModel& camera, double pixel_sigma) {
  const double z = x_c.z();
  const double lateral = z * pixel_sigma / (0.5 * (camera.fx + camera.fy));
  const double sz = camera.depth_sigma(z);
  return std::sqrt(sz * sz + 2.0 * lateral * lateral);
}

std::optional<Mat6> invert_information(const Mat6& information) {
  if (!information.allFinite()) return std::nullopt;
  const Mat6 sym = 0.5 * (information + information.transpose());
  Eigen::LLT<Mat6> llt(sym);
  if (llt.info() != Eigen::Success) return std::nullopt;
  // Reject numerically singular information (e.g. collinear points leave a rotation about their line free).
  const Eigen::Matrix<double, 6, 1> d = llt.matrixL().toDenseMatrix().diagonal();
  if (!(d.minCoeff() > 1e-9 * d.maxCoeff())) return std::nullopt;
  Mat6 cov = llt.solve(Mat6::Identity());
  cov = 0.5 * (cov + cov.transpose());
  if (!cov.allFinite()) return std::nullopt;
  return cov;
}

std::optional<Mat6> rigid_fit_covariance(const Pose& T, const std::vector<Vec3>& x_ref, const std::vector<Vec3>& x_cur,
                                         const std::vector<double>& sigma, bool scale_by_residuals) {
  const size_t n = x_ref.size();
  if (n < 3 || x_cur.size() != n || sigma.size() != n) return std::nullopt;
  const Mat3 R = T.q.toRotationMatrix();
  Mat6 info = Mat6::Zero();
  double chi2 = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(sigma[i] > 0) || !std::isfinite(sigma[i])) return std::nullopt;
    // r = x_ref − (R̂·Exp(dθ)·x_cur + p̂ + dp):  ∂r/∂dp = −I,  ∂r/∂dθ = R̂·[x_cur]×.
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = -Mat3::Identity();
    J.rightCols<3>() = R * skew(x_cur[i]);
    const double w = 1.0 / (sigma[i] * sigma[i]);
    info.noalias() += w * J.transpose() * J;
    chi2 += w * (x_ref[i] - T * x_cur[i]).squaredNorm();
  }
  std::optional<Mat6> cov = invert_information(info);
  if (!cov) return std::nullopt;
  // The factor is floored at 0.1 so a (near) noise-free fit never hands the back end a zero covariance.
  if (scale_by_residuals) *cov *= std::max(0.1, chi2 / static_cast<double>(3 * n - 6));
  if (!cov->allFinite()) return std::nullopt;
  return cov;
}

Mat6 covariance_in_frame(const Mat6& cov, const Pose& T_w_a) {
  // T_a_c = T_a_w · T_w_c with T_a_w exact; the pose of T_w_c does not enter a first-order result with Σ_a_w = 0.
  return compose_covariance(T_w_a.inverse(), Mat6::Zero(), Pose(), cov);
}

}  // namespace vinav
