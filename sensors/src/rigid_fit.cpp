// Weighted Umeyama fit and the SVD projection onto SO(3).
#include "vinav/sensors/rigid_fit.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace vinav {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

RigidFitResult failure(std::string reason) {
  RigidFitResult r;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

std::string check_point_pairs(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, const std::vector<double>& w,
                              size_t min_points) {
  if (src.size() != dst.size())
    return "point sets differ in size (" + std::to_string(src.size()) + " and " + std::to_string(dst.size()) + ")";
  if (src.size() < min_points)
    return "too few points (" + std::to_string(src.size()) + ", need " + std::to_string(min_points) + ")";
  if (!w.empty() && w.size() != src.size()) return "weights differ in size from the points";
  for (size_t i = 0; i < src.size(); ++i)
    if (!src[i].allFinite() || !dst[i].allFinite()) return "non-finite point coordinates";
  for (double x : w)
    if (!(std::isfinite(x) && x >= 0)) return "weights must be finite and >= 0";
  return "";
}

RigidFitResult fit_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, bool estimate_scale,
                              const std::vector<double>& weights) {
  if (std::string e = check_point_pairs(src, dst, weights, 3); !e.empty()) return failure(e);
  const size_t n = src.size();
  double wsum = 0;
  Vec3 ms = Vec3::Zero(), md = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    wsum += w;
    ms += w * src[i];
    md += w * dst[i];
  }
  if (!(wsum > 0)) return failure("all weights are zero");
  ms /= wsum;
  md /= wsum;
  Mat3 C = Mat3::Zero();
  double var_s = 0;
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Vec3 a = src[i] - ms, b = dst[i] - md;
    C += w * b * a.transpose();
    var_s += w * a.squaredNorm();
  }
  C /= wsum;
  var_s /= wsum;
  const Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 d = svd.singularValues();
  if (!(d[0] > 0) || !(d[1] >= 1e-12 * d[0]) || !(var_s > 0))
    return failure("degenerate geometry: the points are (nearly) collinear");
  Vec3 S(1, 1, 1);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S[2] = -1;  // a reflection otherwise
  RigidFitResult r;
  r.singular_values = d;
  r.transform.R = svd.matrixU() * S.asDiagonal() * svd.matrixV().transpose();
  r.transform.scale = estimate_scale ? d.dot(S) / var_s : 1.0;
  r.transform.t = md - r.transform.scale * r.transform.R * ms;
  if (!r.transform.R.allFinite() || !r.transform.t.allFinite() || !(r.transform.scale > 0))
    return failure("non-finite solution");
  r.ok = true;
  return r;
}

Mat3 nearest_rotation(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vec3 S(1, 1, 1);
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S[2] = -1;
  return svd.matrixU() * S.asDiagonal() * svd.matrixV().transpose();
}

}  // namespace vinav
