// 2-D SLAM study plots drawn with OpenCV: the map of one run (truth, estimate, landmarks, 2σ ellipses), the
// N-run average NEES over time with its χ² bounds (log scale), and the vehicle RMSE over time.
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vinav/eval/report/plot_canvas.h"
#include "vinav/eval/report/slam_report.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"

namespace vinav {

using namespace plot;

namespace {

/// 2σ ellipse of a 2x2 covariance around a centre.
void ellipse2s(cv::Mat& img, const Axes& ax, const Eigen::Vector2d& c, const Eigen::Matrix2d& cov,
               const cv::Scalar& col, double min_px_radius = 0.0) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (cov + cov.transpose()));
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 48; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / 48;
    pts.push_back(c + 2.0 * (es.eigenvectors().col(0) * std::sqrt(ev[0]) * std::cos(a) +
                             es.eigenvectors().col(1) * std::sqrt(ev[1]) * std::sin(a)));
  }
  polyline(img, ax, pts, col, 1);
  (void)min_px_radius;
}

void marker_cross(cv::Mat& img, cv::Point p, const cv::Scalar& c, int r = 4) {
  cv::line(img, {p.x - r, p.y - r}, {p.x + r, p.y + r}, c, 2, cv::LINE_AA);
  cv::line(img, {p.x - r, p.y + r}, {p.x + r, p.y - r}, c, 2, cv::LINE_AA);
}

}  // namespace

void plot_slam_map(const std::filesystem::path& png, const SlamStudyData& data, const slam2d::MonteCarloResult& r,
                   const std::string& title) {
  const slam2d::RunTrace& tr = r.trace;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  auto grow = [&](const Eigen::Vector2d& p) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  };
  for (const auto& l : data.world.landmarks) grow(l);
  for (const auto& p : tr.truth) grow(p.head<2>());
  for (const auto& p : tr.estimate) grow(p.head<2>());
  x0 -= 10, x1 += 10, y0 -= 10, y1 += 10;
  // Equal scale in x and y.
  const int plot_w = 1100;
  const double scale = plot_w / (x1 - x0);
  const int plot_h = static_cast<int>(std::lround((y1 - y0) * scale));
  cv::Mat img(plot_h + 150, plot_w + 130, CV_8UC3, cv::Scalar(255, 255, 255));
  Axes ax{cv::Rect(70, 50, plot_w, plot_h), x0, x1, y0, y1};
  draw_frame(img, ax, "x [m]", "y [m]", title);

  for (const auto& w : data.world.waypoints) cv::circle(img, ax.px(w.x(), w.y()), 2, kGrey, -1, cv::LINE_AA);
  std::vector<Eigen::Vector2d> truth, est;
  for (const auto& p : tr.truth) truth.push_back(p.head<2>());
  for (const auto& p : tr.estimate) est.push_back(p.head<2>());
  polyline(img, ax, truth, kBlack, 1);
  polyline(img, ax, est, kBlue, 1);
  // Vehicle 2σ ellipses every ~10 s of scans.
  for (size_t k = 0; k < tr.scan_steps.size(); k += 44) {
    const int step = tr.scan_steps[k];
    ellipse2s(img, ax, tr.estimate[step].head<2>(), tr.pose_cov[k].topLeftCorner<2, 2>(), kBlue);
  }
  for (size_t j = 0; j < data.world.landmarks.size(); ++j) {
    const cv::Point p = ax.px(data.world.landmarks[j].x(), data.world.landmarks[j].y());
    cv::circle(img, p, 5, kGreen, 1, cv::LINE_AA);
  }
  for (size_t j = 0; j < tr.landmarks.size(); ++j) {
    marker_cross(img, ax.px(tr.landmarks[j].x(), tr.landmarks[j].y()), kRed, 3);
    ellipse2s(img, ax, tr.landmarks[j], tr.landmark_cov[j], kRed);
  }
  for (const auto& cp : r.control_points) {
    if (cp.pass != 0) continue;
    const cv::Point p = ax.px(cp.position.x(), cp.position.y());
    cv::rectangle(img, {p.x - 5, p.y - 5}, {p.x + 5, p.y + 5}, kMagenta, 2);
    text(img, fmt::format("CP{}", cp.point + 1), {p.x + 8, p.y - 6}, 0.5, kMagenta);
    const cv::Point t = ax.px(cp.truth.x(), cp.truth.y());
    cv::line(img, p, t, kMagenta, 1, cv::LINE_AA);
  }
  cv::circle(img, ax.px(0, 0), 5, kOrange, 2, cv::LINE_AA);
  legend(img, {ax.area.x + 10, ax.area.y + ax.area.height + 70},
         {{"true path", kBlack}, {"estimated path, 2-sigma ellipses every ~10 s", kBlue}});
  legend(img, {ax.area.x + 390, ax.area.y + ax.area.height + 70},
         {{"true landmarks (circles)", kGreen}, {"estimated landmarks (x), 2-sigma ellipses", kRed}});
  legend(img, {ax.area.x + 760, ax.area.y + ax.area.height + 70},
         {{"control points, line to the closest true pose", kMagenta}, {"waypoints (dots)", kGrey}});
  save_png(png, img);
}

void plot_slam_nees(const std::filesystem::path& png, const slam2d::MonteCarloResult& r, const std::string& title) {
  if (r.scan_t.empty() || r.failed_runs >= r.runs) return;
  double lo = std::min(r.nees_lower, 1.0), hi = std::max(r.nees_upper, 10.0);
  for (double v : r.nees_mean)
    if (std::isfinite(v) && v > 0) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  lo = std::max(lo, 1e-6);  // the axis spans at most 1e-6 .. 1e12
  hi = std::min(hi, 1e12);
  cv::Mat img(560, 1100, CV_8UC3, cv::Scalar(255, 255, 255));
  Axes ax{cv::Rect(70, 50, 1000, 420), 0.0, r.scan_t.back(), std::floor(std::log10(lo)), std::ceil(std::log10(hi)),
          true};
  draw_frame(img, ax, "t [s]", "NEES", title);
  // Pass boundaries.
  for (size_t k = 1; k < r.scan_loop.size(); ++k)
    if (r.scan_loop[k] != r.scan_loop[k - 1]) {
      const cv::Point p = ax.px(r.scan_t[k], std::pow(10.0, ax.y0));
      cv::line(img, {p.x, ax.area.y}, {p.x, ax.area.y + ax.area.height}, kOrange, 1);
    }
  for (double b : {r.nees_lower, r.nees_upper})
    cv::line(img, ax.px(0.0, b), ax.px(r.scan_t.back(), b), kRed, 1, cv::LINE_AA);
  cv::line(img, ax.px(0.0, 3.0), ax.px(r.scan_t.back(), 3.0), kGreen, 1, cv::LINE_AA);
  std::vector<cv::Point> pts;
  for (size_t k = 0; k < r.scan_t.size(); ++k)
    if (std::isfinite(r.nees_mean[k]) && r.nees_mean[k] > 0) pts.push_back(ax.px(r.scan_t[k], r.nees_mean[k]));
  cv::polylines(img, pts, false, kBlue, 1, cv::LINE_AA);
  if (r.inconsistent_from_s >= 0) {
    const cv::Point p = ax.px(r.inconsistent_from_s, std::pow(10.0, ax.y1));
    cv::line(img, {p.x, ax.area.y}, {p.x, ax.area.y + ax.area.height}, kMagenta, 2);
    text(img, fmt::format("above the bounds from {:.0f} s on", r.inconsistent_from_s), {p.x + 5, ax.area.y + 16}, 0.45,
         kMagenta);
  }
  legend(img, {ax.area.x + 10, ax.area.y + ax.area.height + 62},
         {{fmt::format("{}-run average NEES (3 dof)", r.runs - r.failed_runs), kBlue},
          {fmt::format("95 % bounds [{:.2f}, {:.2f}]", r.nees_lower, r.nees_upper), kRed}});
  legend(img, {ax.area.x + 420, ax.area.y + ax.area.height + 62},
         {{"expected value 3", kGreen}, {"start of a new pass (loop)", kOrange}});
  save_png(png, img);
}

void plot_slam_rmse(const std::filesystem::path& png, const slam2d::MonteCarloResult& r, const std::string& title) {
  if (r.scan_t.empty() || r.failed_runs >= r.runs) return;
  double hi = 0.0;
  for (size_t k = 0; k < r.scan_t.size(); ++k)
    if (std::isfinite(r.rmse_pos[k]) && std::isfinite(r.rmse_phi[k]))
      hi = std::max({hi, r.rmse_pos[k], r.rmse_phi[k] * 180.0 / 3.14159265358979323846});
  hi = std::min(hi, 1e9);
  cv::Mat img(560, 1100, CV_8UC3, cv::Scalar(255, 255, 255));
  Axes ax{cv::Rect(70, 50, 1000, 420), 0.0, r.scan_t.back(), 0.0, std::max(hi * 1.05, 1e-3)};
  draw_frame(img, ax, "t [s]", "RMSE", title);
  std::vector<Eigen::Vector2d> pos, head;
  for (size_t k = 0; k < r.scan_t.size(); ++k) {
    pos.emplace_back(r.scan_t[k], r.rmse_pos[k]);
    head.emplace_back(r.scan_t[k], r.rmse_phi[k] * 180.0 / 3.14159265358979323846);
  }
  polyline(img, ax, pos, kBlue, 1);
  polyline(img, ax, head, kRed, 1);
  legend(img, {ax.area.x + 10, ax.area.y + ax.area.height + 62},
         {{"position RMSE [m]", kBlue}, {"heading RMSE [deg]", kRed}});
  save_png(png, img);
}

}  // namespace vinav
