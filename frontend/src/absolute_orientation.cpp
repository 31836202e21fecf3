// Umeyama closed form, the paper's four-point initial values and its Φ-Ω-K similarity adjustment.
#include "vinav/frontend/absolute_orientation.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

namespace {
constexpr EnumName<AbsoluteOrientationMethod> kMethodNames[] = {
    {AbsoluteOrientationMethod::ClosedForm, "closed_form"},
    {AbsoluteOrientationMethod::PaperAdjustment, "paper"},
    {AbsoluteOrientationMethod::FourPoint, "four_point"}};
}  // namespace

bool parse_absolute_orientation_method(const std::string& name, AbsoluteOrientationMethod* method) {
  return parse_enum_name(kMethodNames, name, method);
}

const char* to_string(AbsoluteOrientationMethod method) { return enum_to_name(kMethodNames, method); }

std::vector<std::string> absolute_orientation_method_names() { return enum_value_names(kMethodNames); }

bool AbsoluteOrientationOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .integer("max_iterations", max_iterations, 1, 10000)
      .number("tolerance", tolerance, Bounds::positive())
      .integer("neighbourhood", neighbourhood, 0, 1000)
      .number("degenerate_ratio", degenerate_ratio, Bounds::open(0.0, 1.0))
      .ok();
}

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

AbsoluteOrientationResult failure(const std::string& reason) {
  AbsoluteOrientationResult r;
  r.ok = false;
  r.reason = reason;
  return r;
}

double rmse_of(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, const SimilarityTransform& T) {
  double s = 0;
  for (size_t i = 0; i < src.size(); ++i) s += (dst[i] - T.apply(src[i])).squaredNorm();
  return src.empty() ? 0.0 : std::sqrt(s / src.size());
}

/// Singular values of the centred points, largest first.
Vec3 spread(const std::vector<Vec3>& p) {
  Vec3 mean = Vec3::Zero();
  for (const auto& x : p) mean += x;
  mean /= static_cast<double>(p.size());
  Mat3 C = Mat3::Zero();
  for (const auto& x : p) C += (x - mean) * (x - mean).transpose();
  Eigen::JacobiSVD<Mat3> svd(C);
  return svd.singularValues().cwiseMax(0.0).cwiseSqrt();
}

/// Rotation taking the triad (a, b) in src to the triad (c, d) in dst.
Mat3 triad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  auto frame = [](const Vec3& u, const Vec3& v) {
    Mat3 F;
    const Vec3 e1 = u.normalized();
    const Vec3 e3 = u.cross(v).normalized();
    F.col(0) = e1;
    F.col(1) = e3.cross(e1);
    F.col(2) = e3;
    return F;
  };
  return frame(c, d) * frame(a, b).transpose();
}

}  // namespace

Mat3 rotation_phi_omega_kappa(double phi, double omega, double kappa) {
  return (Eigen::AngleAxisd(phi, Vec3::UnitY()) * Eigen::AngleAxisd(omega, Vec3::UnitX()) *
          Eigen::AngleAxisd(kappa, Vec3::UnitZ()))
      .toRotationMatrix();
}

bool points_collinear(const std::vector<Vec3>& points, double ratio) {
  if (points.size() < 3) return true;
  const Vec3 s = spread(points);
  return !(s[0] > 0) || s[1] < ratio * s[0];
}

AbsoluteOrientationResult umeyama(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, bool estimate_scale,
                                  const std::vector<double>& weights) {
  const RigidFitResult fit = fit_similarity(src, dst, estimate_scale, weights);
  if (!fit.ok) return failure(fit.reason);
  AbsoluteOrientationResult r;
  r.ok = true;
  r.transform = fit.transform;
  r.rmse = rmse_of(src, dst, r.transform);
  return r;
}

AbsoluteOrientationResult four_point_initial(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                             const AbsoluteOrientationOptions& options) {
  if (std::string e = check_point_pairs(src, dst, {}, 3); !e.empty()) return failure(e);
  if (points_collinear(src, options.degenerate_ratio)) return failure("degenerate geometry: collinear points");
  const size_t n = src.size();
  Vec3 centroid = Vec3::Zero();
  for (const auto& x : src) centroid += x;
  centroid /= static_cast<double>(n);
  // Four far apart: farthest from the centroid, farthest from that, farthest from their line, from their plane.
  auto argmax = [&](auto&& score) {
    size_t best = 0;
    double best_v = -1;
    for (size_t i = 0; i < n; ++i) {
      const double v = score(src[i]);
      if (v > best_v) best_v = v, best = i;
    }
    return best;
  };
  std::vector<size_t> idx;
  idx.push_back(argmax([&](const Vec3& x) { return (x - centroid).squaredNorm(); }));
  const Vec3 a = src[idx[0]];
  idx.push_back(argmax([&](const Vec3& x) { return (x - a).squaredNorm(); }));
  const Vec3 ab = (src[idx[1]] - a).normalized();
  idx.push_back(argmax([&](const Vec3& x) { return ((x - a) - ab * ab.dot(x - a)).squaredNorm(); }));
  const Vec3 normal = ab.cross(src[idx[2]] - a).normalized();
  if (n >= 4) {
    const size_t d = argmax([&](const Vec3& x) { return std::abs(normal.dot(x - a)); });
    if (std::find(idx.begin(), idx.end(), d) == idx.end()) idx.push_back(d);
  }
  // Neighbourhood averaging: each chosen point with its nearest neighbours (in src), same indices in dst.
  std::vector<Vec3> ps, pd;
  const size_t k = std::min<size_t>(static_cast<size_t>(options.neighbourhood), n - 1);
  std::vector<std::pair<double, size_t>> dist(n);
  for (size_t c : idx) {
    for (size_t i = 0; i < n; ++i) dist[i] = {(src[i] - src[c]).squaredNorm(), i};
    std::partial_sort(dist.begin(), dist.begin() + k + 1, dist.end());
    Vec3 s = Vec3::Zero(), d = Vec3::Zero();
    for (size_t j = 0; j <= k; ++j) s += src[dist[j].second], d += dst[dist[j].second];
    ps.push_back(s / double(k + 1));
    pd.push_back(d / double(k + 1));
  }
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (size_t i = 0; i < ps.size(); ++i) cs += ps[i], cd += pd[i];
  cs /= double(ps.size());
  cd /= double(pd.size());
  AbsoluteOrientationResult r;
  double ss = 0, sd = 0;
  for (size_t i = 0; i < ps.size(); ++i) ss += (ps[i] - cs).norm(), sd += (pd[i] - cd).norm();
  if (!(ss > 0)) return failure("degenerate geometry: coincident points");
  r.transform.scale = options.estimate_scale ? sd / ss : 1.0;
  const Vec3 u = ps[1] - ps[0], v = ps[2] - ps[0], u2 = pd[1] - pd[0], v2 = pd[2] - pd[0];
  if (u.cross(v).norm() < options.degenerate_ratio * u.squaredNorm() || u2.cross(v2).norm() <= 0)
    return failure("degenerate geometry: collinear points");
  r.transform.R = triad(u, v, u2, v2);
  r.transform.t = cd - r.transform.scale * r.transform.R * cs;
  if (!r.transform.R.allFinite() || !r.transform.t.allFinite() || !(r.transform.scale > 0))
    return failure("non-finite solution");
  r.ok = true;
  r.rmse = rmse_of(src, dst, r.transform);
  return r;
}

AbsoluteOrientationResult paper_similarity_adjustment(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                                      const SimilarityTransform& initial,
                                                      const AbsoluteOrientationOptions& options,
                                                      const std::vector<double>& weights) {
  if (std::string e = check_point_pairs(src, dst, weights, 3); !e.empty()) return failure(e);
  if (points_collinear(src, options.degenerate_ratio)) return failure("degenerate geometry: collinear points");
  const int dim = options.estimate_scale ? 7 : 6;  // [Φ, Ω, K, ΔX(3), λ]
  Mat3 R_base = initial.R;
  double lambda = options.estimate_scale ? initial.scale : 1.0;
  Vec3 dX = initial.t;
  const Mat3 Gx = (Mat3() << 0, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  const Mat3 Gy = (Mat3() << 0, 0, 1, 0, 0, 0, -1, 0, 0).finished();
  const Mat3 Gz = (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 0).finished();
  AbsoluteOrientationResult r;
  for (int it = 1; it <= options.max_iterations; ++it) {
    // Linearise dst_i = λ R(Φ,Ω,K) R_base src_i + ΔX at Φ = Ω = K = 0: ∂R/∂Φ = Gy, ∂R/∂Ω = Gx, ∂R/∂K = Gz.
    Eigen::Matrix<double, 7, 7> N = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
    for (size_t i = 0; i < src.size(); ++i) {
      const double w = weights.empty() ? 1.0 : weights[i];
      const Vec3 q = R_base * src[i];
      Eigen::Matrix<double, 3, 7> J;
      J.col(0) = lambda * Gy * q;
      J.col(1) = lambda * Gx * q;
      J.col(2) = lambda * Gz * q;
      J.block<3, 3>(0, 3).setIdentity();
      J.col(6) = q;
      const Vec3 res = dst[i] - (lambda * q + dX);
      N.noalias() += w * J.transpose() * J;
      b.noalias() += w * J.transpose() * res;
    }
    Eigen::Matrix<double, 7, 1> delta = Eigen::Matrix<double, 7, 1>::Zero();
    Eigen::LDLT<Eigen::MatrixXd> ldlt(N.topLeftCorner(dim, dim));
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return failure("degenerate normal equations");
    delta.head(dim) = ldlt.solve(b.head(dim));
    if (!delta.allFinite()) return failure("non-finite correction");
    R_base = rotation_phi_omega_kappa(delta[0], delta[1], delta[2]) * R_base;
    dX += delta.segment<3>(3);
    if (options.estimate_scale) lambda += delta[6];
    r.iterations = it;
    const double step = std::max(delta.head<3>().cwiseAbs().maxCoeff(),
                                 std::max(delta.segment<3>(3).cwiseAbs().maxCoeff(), std::abs(delta[6])));
    if (step < options.tolerance) break;
  }
  // Re-orthonormalise the accumulated rotation (products of many small rotations drift by ~1e-16 per step).
  r.transform.R = nearest_rotation(R_base);
  r.transform.t = dX;
  r.transform.scale = lambda;
  if (!(lambda > 0)) return failure("scale did not stay positive");
  r.ok = true;
  r.rmse = rmse_of(src, dst, r.transform);
  return r;
}

AbsoluteOrientationResult estimate_absolute_orientation(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                                        const AbsoluteOrientationOptions& options,
                                                        const std::vector<double>& weights) {
  switch (options.method) {
    case AbsoluteOrientationMethod::ClosedForm: return umeyama(src, dst, options.estimate_scale, weights);
    case AbsoluteOrientationMethod::FourPoint: return four_point_initial(src, dst, options);
    case AbsoluteOrientationMethod::PaperAdjustment: {
      const AbsoluteOrientationResult init = four_point_initial(src, dst, options);
      if (!init.ok) return init;
      return paper_similarity_adjustment(src, dst, init.transform, options, weights);
    }
  }
  return failure("unknown method");
}

}  // namespace vinav
