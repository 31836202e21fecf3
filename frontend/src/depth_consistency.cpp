// Depth residuals of one registered depth image against another under a relative pose, and what explains them.
#include "vinav/frontend/depth_consistency.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/pixel_rays.h"

namespace vinav {

bool DepthPairOptions::IsValid(std::string* error) const {
  const int window = (2 * plane_half_window + 1) * (2 * plane_half_window + 1);
  return FieldCheck(error)
      .integer("grid_step_px", grid_step_px, 1)
      .integer("plane_stride_px", plane_stride_px, 1, 20)
      .integer("plane_half_window", plane_half_window, 1, 20 / std::max(1, plane_stride_px))
      .integer("min_plane_points", min_plane_points, 3, window)
      .number("min_cos_incidence", min_cos_incidence, Bounds::closed_open(0, 1))
      .number("max_relative_jump", max_relative_jump, Bounds::positive())
      .number("max_residual_m", max_residual_m, Bounds::positive(), "m")
      .number("disparity_step", disparity_step, Bounds::non_negative(), "1/m")
      .ok();
}

DepthPairResiduals::DepthPairResiduals(const CameraModel& camera, const DepthPairOptions& options)
    : camera_(camera), options_(options) {
  std::string why;
  if (!camera.IsValid(&why)) throw std::invalid_argument("camera model: " + why);
  if (!options.IsValid(&why)) throw std::invalid_argument("depth pair options: " + why);
  rays_ = undistorted_pixel_rays(camera);
}

std::vector<DepthResidual> DepthPairResiduals::operator()(const cv::Mat& depth_a, const cv::Mat& depth_b,
                                                          const Pose& T_b_a) const {
  const int W = camera_.width, H = camera_.height;
  for (const cv::Mat* d : {&depth_a, &depth_b})
    if (d->type() != CV_32FC1 || d->cols != W || d->rows != H)
      throw std::invalid_argument("depth_pair_residuals: depth images must be CV_32FC1 of " + std::to_string(W) + "x" +
                                  std::to_string(H));
  const DepthPairOptions& o = options_;
  const auto valid = [&](float z) { return z >= camera_.depth_min && z <= camera_.depth_max; };
  // σ of one pixel's depth: the model's noise and the disparity quantisation (uniform: step² / 12).
  const auto pixel_sigma = [&](double z) {
    const double q = o.disparity_step * z * z;
    return std::sqrt(camera_.depth_sigma(z) * camera_.depth_sigma(z) + q * q / 12.0);
  };
  const Mat3 R_b_a = T_b_a.q.toRotationMatrix();
  const int h = o.plane_half_window, st = o.plane_stride_px;
  std::vector<DepthResidual> out;
  for (int v = 0; v < H; v += o.grid_step_px)
    for (int u = 0; u < W; u += o.grid_step_px) {
      const float z_a = depth_a.at<float>(v, u);
      if (!valid(z_a)) continue;
      const Vec3 ray_a(ray(u, v).x(), ray(u, v).y(), 1.0);
      const Vec3 x_b = T_b_a * (ray_a * z_a);
      if (x_b.z() < camera_.depth_min) continue;
      const Eigen::Vector2d raw = camera_.distort(camera_.project(x_b));
      const int ub = static_cast<int>(std::lround(raw.x())), vb = static_cast<int>(std::lround(raw.y()));
      if (ub - h * st < 0 || vb - h * st < 0 || ub + h * st >= W || vb + h * st >= H) continue;
      // b's measured point at the nearest pixel; no depth edge among its 3 x 3 neighbours.
      const float z_c = depth_b.at<float>(vb, ub);
      if (!valid(z_c)) continue;
      bool edge = false;
      for (int j = -1; j <= 1 && !edge; ++j)
        for (int i = -1; i <= 1 && !edge; ++i) {
          const float z = depth_b.at<float>(vb + j, ub + i);
          edge = !valid(z) || std::abs(z - z_c) > o.max_relative_jump * z_c;
        }
      if (edge) continue;
      // b's surface orientation: the normal of the plane through the window's points (least-scatter direction).
      Vec3 sum = Vec3::Zero();
      Mat3 scatter = Mat3::Zero();
      int m = 0;
      for (int j = -h; j <= h; ++j)
        for (int i = -h; i <= h; ++i) {
          const int ui = ub + i * st, vj = vb + j * st;
          const float z = depth_b.at<float>(vj, ui);
          if (!valid(z)) continue;
          const Vec3 P(ray(ui, vj).x() * z, ray(ui, vj).y() * z, z);
          sum += P;
          scatter += P * P.transpose();
          ++m;
        }
      if (m < o.min_plane_points) continue;
      const Vec3 mean = sum / m;
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter / m - mean * mean.transpose());
      const Vec3 n = eig.eigenvectors().col(0);
      const Vec3 d_b = x_b / x_b.z();
      const double nd = n.dot(d_b);
      if (std::abs(nd) / d_b.norm() < o.min_cos_incidence) continue;
      // Where x_b's ray meets the plane through b's point with that normal (the nearest pixel's ray is within half a
      // pixel of x_b's): t · d_b with n·(t d_b − P_c) = 0; r in depth units along the ray.
      const Vec3 ray_c(ray(ub, vb).x(), ray(ub, vb).y(), 1.0);
      const double r = n.dot(ray_c * z_c) / nd - x_b.z();
      if (!(std::abs(r) <= o.max_residual_m)) continue;
      DepthResidual s;
      s.grid_u = u / o.grid_step_px;
      s.grid_v = v / o.grid_step_px;
      s.xy_b = d_b.head<2>();
      s.z_b = x_b.z();
      s.residual_m = r;
      // ∂r/∂x_b = −nᵀ / (n·d_b) at a point on the plane; a's depth error moves x_b along R_b_a · ray_a.
      const double c_a = -n.dot(R_b_a * ray_a) / nd;
      const double c_b = n.dot(ray_c) / nd;  // b's depth error moves its point along its ray
      s.sigma_m = std::hypot(c_a * pixel_sigma(z_a), c_b * pixel_sigma(z_c));
      s.J.head<3>() = -n.transpose() / nd;
      s.J.tail<3>() = -x_b.cross(n).transpose() / nd;
      out.push_back(s);
    }
  return out;
}

namespace {

/// Fraction of Σy² that the least-squares fit of y on the columns of A explains, and the fit.
double explained(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, Eigen::VectorXd* fit = nullptr) {
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(y);
  if (fit) *fit = x;
  const double ss = y.squaredNorm();
  return ss > 0 ? 1.0 - (y - A * x).squaredNorm() / ss : 0.0;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

DepthPairStructure analyse_depth_residuals(const std::vector<DepthResidual>& res) {
  DepthPairStructure s;
  const int n = static_cast<int>(res.size());
  s.samples = n;
  if (n < 20) return s;
  constexpr int kSmoothTerms = 6;  // 1, x, y, x², xy, y²
  Eigen::VectorXd y(n);
  Eigen::MatrixXd offset(n, 1), smooth(n, 6 + kSmoothTerms);
  double sum_r = 0.0;
  for (int i = 0; i < n; ++i) {
    const DepthResidual& r = res[static_cast<size_t>(i)];
    const double w = 1.0 / r.sigma_m;
    y(i) = r.residual_m * w;
    offset(i, 0) = w;
    smooth.block<1, 6>(i, 0) = r.J * w;
    const double a = r.xy_b.x(), b = r.xy_b.y();
    smooth.block<1, kSmoothTerms>(i, 6) << 1.0, a, b, a * a, a * b, b * b;
    sum_r += r.residual_m;
  }
  s.rms_normalised = std::sqrt(y.squaredNorm() / n);
  s.mean_normalised = y.mean();
  s.mean_mm = 1e3 * sum_r / n;
  std::vector<double> yv(y.data(), y.data() + n);
  const double med = median_of(yv);
  for (double& v : yv) v = std::abs(v - med);
  s.robust_sigma_normalised = 1.4826 * median_of(yv);
  s.explained_offset = explained(offset, y);
  Eigen::VectorXd rigid;
  s.explained_rigid = explained(smooth.leftCols(6), y, &rigid);
  s.pose_correction = rigid;
  Eigen::VectorXd plane;
  s.explained_plane = explained(smooth.middleCols(6, 3), y, &plane);
  s.plane_field = plane;
  Eigen::VectorXd full;
  s.explained_smooth = explained(smooth, y, &full);
  s.null_offset = 1.0 / n;
  s.null_rigid = 6.0 / n;
  s.null_smooth = (6.0 + kSmoothTerms) / n;
  // Correlation of what is left between horizontally neighbouring grid samples.
  const Eigen::VectorXd left = y - smooth * full;
  std::map<std::pair<int, int>, double> at;
  for (int i = 0; i < n; ++i) at[{res[static_cast<size_t>(i)].grid_v, res[static_cast<size_t>(i)].grid_u}] = left(i);
  double sxy = 0, sxx = 0, syy = 0, mx = 0, my = 0;
  std::vector<std::pair<double, double>> pairs;
  for (const auto& [key, value] : at) {
    const auto next = at.find({key.first, key.second + 1});
    if (next != at.end()) pairs.emplace_back(value, next->second);
  }
  if (pairs.size() >= 3) {
    for (const auto& [a, b] : pairs) mx += a, my += b;
    mx /= pairs.size(), my /= pairs.size();
    for (const auto& [a, b] : pairs) sxy += (a - mx) * (b - my), sxx += (a - mx) * (a - mx), syy += (b - my) * (b - my);
    s.neighbour_correlation = sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
  }
  return s;
}

}  // namespace vinav
