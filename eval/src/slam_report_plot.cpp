// 2-D SLAM study plots drawn with OpenCV: the map of one run (truth, estimate, landmarks, 2σ ellipses), the
// N-run average NEES over time with its χ² bounds (log scale), and the vehicle RMSE over time.
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vinav/eval/slam_report.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"

namespace vinav {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(170, 170, 170), kLightGrey(225, 225, 225), kBlue(200, 90, 20),
    kRed(30, 30, 210), kGreen(40, 150, 40), kMagenta(160, 40, 160), kOrange(0, 140, 255);

/// Maps data coordinates to pixels inside a plot rectangle; y up. Optional log10 y.
struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  bool log_y = false;
  cv::Point px(double x, double y) const {
    const double yy = log_y ? std::log10(std::max(y, 1e-300)) : y;
    const double u = (x - x0) / (x1 - x0), v = (yy - y0) / (y1 - y0);
    return {area.x + static_cast<int>(std::lround(u * area.width)),
            area.y + area.height - static_cast<int>(std::lround(v * area.height))};
  }
};

double nice_step(double span, int target) {
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double raw = span / target, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, const cv::Scalar& c = kBlack,
          int thickness = 1) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

std::string tick_label(double v) {
  if (std::abs(v) >= 1000 || (std::abs(v) < 0.01 && v != 0.0)) return fmt::format("{:g}", v);
  return fmt::format("{:g}", std::round(v * 1000.0) / 1000.0);
}

void draw_frame(cv::Mat& img, const Axes& ax, const std::string& xlabel, const std::string& ylabel,
                const std::string& title) {
  // Grid and ticks.
  const double sx = nice_step(ax.x1 - ax.x0, 8);
  for (double x = std::ceil(ax.x0 / sx) * sx; x <= ax.x1 + 1e-9; x += sx) {
    const cv::Point p = ax.px(x, ax.log_y ? std::pow(10.0, ax.y0) : ax.y0);
    cv::line(img, {p.x, ax.area.y}, {p.x, ax.area.y + ax.area.height}, kLightGrey, 1);
    text(img, tick_label(x), {p.x - 12, ax.area.y + ax.area.height + 18});
  }
  if (ax.log_y) {
    for (int e = static_cast<int>(std::floor(ax.y0)); e <= static_cast<int>(std::ceil(ax.y1)); ++e)
      for (int m = 1; m < 10; ++m) {
        const double y = m * std::pow(10.0, e), ly = std::log10(y);
        if (ly < ax.y0 - 1e-9 || ly > ax.y1 + 1e-9) continue;
        const cv::Point p = ax.px(ax.x0, y);
        cv::line(img, {ax.area.x, p.y}, {ax.area.x + ax.area.width, p.y}, m == 1 ? kGrey : kLightGrey, 1);
        if (m == 1 || m == 3) text(img, tick_label(y), {ax.area.x - 48, p.y + 5});
      }
  } else {
    const double sy = nice_step(ax.y1 - ax.y0, 8);
    for (double y = std::ceil(ax.y0 / sy) * sy; y <= ax.y1 + 1e-9; y += sy) {
      const cv::Point p = ax.px(ax.x0, y);
      cv::line(img, {ax.area.x, p.y}, {ax.area.x + ax.area.width, p.y}, kLightGrey, 1);
      text(img, tick_label(y), {ax.area.x - 48, p.y + 5});
    }
  }
  cv::rectangle(img, ax.area, kBlack, 1);
  text(img, xlabel, {ax.area.x + ax.area.width / 2 - 30, ax.area.y + ax.area.height + 40}, 0.5);
  text(img, ylabel, {8, ax.area.y - 10}, 0.5);
  text(img, title, {ax.area.x, 24}, 0.6, kBlack, 1);
}

void polyline(cv::Mat& img, const Axes& ax, const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& c, int w = 1) {
  if (pts.size() < 2) return;
  std::vector<cv::Point> p;
  p.reserve(pts.size());
  for (const auto& q : pts) p.push_back(ax.px(q.x(), q.y()));
  cv::polylines(img, p, false, c, w, cv::LINE_AA);
}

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

void save_png(const std::filesystem::path& png, const cv::Mat& img) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) throw InputError(png, 0, "PNG encoding failed");
  write_file_atomically(png, std::string(buf.begin(), buf.end()));
}

void legend(cv::Mat& img, cv::Point at, const std::vector<std::pair<std::string, cv::Scalar>>& items) {
  for (size_t i = 0; i < items.size(); ++i) {
    const int y = at.y + static_cast<int>(i) * 18;
    cv::line(img, {at.x, y - 4}, {at.x + 22, y - 4}, items[i].second, 2, cv::LINE_AA);
    text(img, items[i].first, {at.x + 28, y});
  }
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
