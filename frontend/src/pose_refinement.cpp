// Gauss-Newton / IRLS motion-only pose refinement on reprojection errors.
#include "vinav/frontend/pose_refinement.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "vinav/frontend/pose_covariance.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

bool PoseRefinementOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .integer("max_iterations", max_iterations, 1, 1000)
      .integer("rounds", rounds, 1, 100)
      .number("huber_px", huber_px, Bounds::positive())
      .number("outlier_px", outlier_px, Bounds::positive())
      .number("min_depth_m", min_depth_m, Bounds::positive())
      .integer("min_observations", min_observations, 4, 1000000)
      .number("max_correction_m", max_correction_m, Bounds::positive())
      .number("max_correction_rad", max_correction_rad, Bounds::positive())
      .ok();
}

namespace {

struct Linearisation {
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  double cost = 0, sq = 0;  // robust cost, plain squared residuals of the used inliers
  int used = 0;
};

/// Builds JᵀWJ and JᵀWr at T for the active observations.
Linearisation linearise(const Pose& T, const std::vector<Vec3>& x_w, const std::vector<Eigen::Vector2d>& uv,
                        const std::vector<double>& weight, const std::vector<char>& active, const CameraModel& cam,
                        const PoseRefinementOptions& o, bool with_jacobian) {
  Linearisation L;
  const Mat3 Rt = T.q.toRotationMatrix().transpose();
  ReprojectionTerm term;
  for (size_t i = 0; i < x_w.size(); ++i) {
    if (!active[i]) continue;
    if (!reprojection_term(T, Rt, x_w[i], uv[i], cam, o.min_depth_m, &term)) continue;
    const double e = term.r.norm();
    const double w = huber_weight(e, o.huber_px) * (weight.empty() ? 1.0 : weight[i]);
    L.cost += (weight.empty() ? 1.0 : weight[i]) * (e <= o.huber_px ? e * e : 2 * o.huber_px * e - o.huber_px * o.huber_px);
    L.sq += e * e;
    ++L.used;
    if (!with_jacobian) continue;
    L.H.noalias() += w * term.J_pose.transpose() * term.J_pose;
    L.g.noalias() += w * term.J_pose.transpose() * term.r;
  }
  return L;
}

}  // namespace

bool reprojection_term(const Pose& T, const Mat3& Rt, const Vec3& X, const Eigen::Vector2d& uv, const CameraModel& cam,
                       double min_depth_m, ReprojectionTerm* term) {
  const Vec3 xc = Rt * (X - T.p);
  if (xc.z() < min_depth_m) return false;
  const double iz = 1.0 / xc.z();
  term->r = uv - Eigen::Vector2d(cam.fx * xc.x() * iz + cam.cx, cam.fy * xc.y() * iz + cam.cy);
  Eigen::Matrix<double, 2, 3> Jp;
  Jp << cam.fx * iz, 0, -cam.fx * xc.x() * iz * iz, 0, cam.fy * iz, -cam.fy * xc.y() * iz * iz;
  // x_c = Exp(−dθ)·R̂ᵀ·(X − p̂ − dp):  ∂x_c/∂dp = −R̂ᵀ,  ∂x_c/∂dθ = [x_c]×,  ∂x_c/∂X = R̂ᵀ;  r = uv − π(x_c).
  term->J_pose.leftCols<3>() = Jp * Rt;
  term->J_pose.rightCols<3>() = -Jp * skew(xc);
  term->J_point = -Jp * Rt;
  return true;
}

PoseRefinementResult refine_pose_reprojection(const Pose& T0, const std::vector<Vec3>& x_w,
                                              const std::vector<Eigen::Vector2d>& uv, const CameraModel& cam,
                                              const PoseRefinementOptions& o, const std::vector<double>& weight) {
  PoseRefinementResult out;
  out.T_w_c = T0;
  out.observations = static_cast<int>(x_w.size());
  out.inlier.assign(x_w.size(), 0);
  auto fail = [&](std::string reason) {
    out.ok = false;
    out.reason = std::move(reason);
    out.T_w_c = T0;
    return out;
  };
  if (uv.size() != x_w.size() || (!weight.empty() && weight.size() != x_w.size()))
    return fail("refinement: input sizes differ");
  std::vector<char> active(x_w.size(), 0);
  for (size_t i = 0; i < x_w.size(); ++i)
    active[i] = x_w[i].allFinite() && uv[i].allFinite() && (weight.empty() || (weight[i] > 0 && std::isfinite(weight[i])));
  Pose T = T0;
  int total_iterations = 0;
  for (int round = 0; round < o.rounds; ++round) {
    double lambda = 1e-4;
    Linearisation L = linearise(T, x_w, uv, weight, active, cam, o, true);
    if (L.used < o.min_observations)
      return fail("refinement: too few observations (" + std::to_string(L.used) + ")");
    for (int it = 0; it < o.max_iterations; ++it, ++total_iterations) {
      Mat6 A = L.H;
      A.diagonal() *= (1.0 + lambda);
      const Vec6 dx = A.ldlt().solve(-L.g);
      if (!dx.allFinite()) return fail("refinement: non-finite step");
      const Pose Tn = T.boxplus(dx);
      const Linearisation Ln = linearise(Tn, x_w, uv, weight, active, cam, o, true);
      if (Ln.used >= o.min_observations && Ln.cost <= L.cost) {
        T = Tn;
        L = Ln;
        lambda = std::max(1e-7, lambda * 0.3);
        if (dx.head<3>().norm() < 1e-7 && dx.tail<3>().norm() < 1e-8) break;
      } else {
        lambda *= 10.0;
        if (lambda > 1e4) break;
      }
    }
    // Drop outliers for the next round (and for the final inlier set).
    const Mat3 Rt = T.q.toRotationMatrix().transpose();
    for (size_t i = 0; i < x_w.size(); ++i) {
      if (!active[i]) continue;
      const Vec3 xc = Rt * (x_w[i] - T.p);
      if (xc.z() < o.min_depth_m) {
        active[i] = 0;
        continue;
      }
      const Eigen::Vector2d r = uv[i] - cam.project(xc);
      if (r.norm() > o.outlier_px) active[i] = 0;
    }
  }
  const Linearisation L = linearise(T, x_w, uv, weight, active, cam, o, true);
  out.iterations = total_iterations;
  out.inliers = L.used;
  if (L.used < o.min_observations) return fail("refinement: too few inliers (" + std::to_string(L.used) + ")");
  if ((T.p - T0.p).norm() > o.max_correction_m || rotation_angle(T.q, T0.q) > o.max_correction_rad)
    return fail("refinement: moved too far from the initial pose");
  const std::optional<Mat6> info_inv = invert_information(L.H);
  if (!info_inv) return fail("refinement: singular information matrix");
  // σ̂² of unit weight from the Huber-weighted residuals, floored (as for the rigid fit) to stay positive.
  const double dof = std::max(1, 2 * L.used - 6);
  const double s2 = std::max(0.1, L.cost / dof);
  out.cov = *info_inv * s2;
  out.rmse_px = std::sqrt(L.sq / L.used);
  for (size_t i = 0; i < x_w.size(); ++i) out.inlier[i] = active[i];
  out.T_w_c = T;
  out.ok = T.p.allFinite() && T.q.coeffs().allFinite() && out.cov.allFinite();
  if (!out.ok) return fail("refinement: non-finite result");
  return out;
}

}  // namespace vinav
