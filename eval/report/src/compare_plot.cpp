// The PNGs of `vinav compare` (see compare_plot.h), on the shared plot canvas.
#include "vinav/eval/report/compare_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "vinav/eval/report/plot_canvas.h"

namespace vinav {

using namespace plot;

namespace {

constexpr int kWidth = 1100, kLeft = 80, kPanelH = 260, kGap = 95;

cv::Scalar colour_of(const std::string& file) {
  if (file == "vo.tum") return kBlue;
  if (file == "fused_frames.tum") return kLightGrey;
  if (file == "fused.tum") return kGreen;
  if (file == "smoothed.tum") return kMagenta;
  if (file == "window.tum") return kGrey;
  if (file == "window_lag.tum") return kOrange;
  return kRed;  // batch.tum
}

void bounds(const std::vector<Eigen::Vector2d>& pts, double* x0, double* x1, double* y0, double* y1) {
  for (const Eigen::Vector2d& p : pts)
    *x0 = std::min(*x0, p.x()), *x1 = std::max(*x1, p.x()), *y0 = std::min(*y0, p.y()), *y1 = std::max(*y1, p.y());
}

std::string trajectories_png(const RunComparison& r, const std::filesystem::path& png) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  bounds(r.reference_xy, &x0, &x1, &y0, &y1);
  for (const TrajectoryComparison& c : r.rows) bounds(c.aligned_xy, &x0, &x1, &y0, &y1);
  if (x0 > x1) return "";
  const int size = 760, top = 40, legend_h = 22 * static_cast<int>(r.rows.size() + 1) + 40;
  const double span = std::max({x1 - x0, y1 - y0, 0.05}) * 1.1, cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  cv::Mat img(top + size + 60 + legend_h, kLeft + size + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax{cv::Rect(kLeft, top, size, size), cx - span / 2, cx + span / 2, cy - span / 2, cy + span / 2};
  draw_frame(img, ax, "x (m)", "y (m)", "trajectories from above: " + r.run.filename().string());
  polyline(img, ax, r.reference_xy, kBlack, 2);
  std::vector<std::pair<std::string, cv::Scalar>> items{{"reference: " + r.reference.substr(0, 90), kBlack}};
  for (const TrajectoryComparison& c : r.rows) {
    if (c.aligned_xy.empty()) continue;
    polyline(img, ax, c.aligned_xy, colour_of(c.file), c.file == "fused.tum" || c.file == "batch.tum" ? 2 : 1);
    items.push_back({fmt::format("{} (ATE {:.2f} cm)", c.file, 100 * c.ate_rmse), colour_of(c.file)});
  }
  legend(img, {kLeft + 10, top + size + 55}, items);
  save_png(png, img);
  return png.filename().string();
}

std::string error_png(const RunComparison& r, const std::filesystem::path& png) {
  double t1 = 1e-3, e1 = 1e-3;
  bool any = false;
  for (const TrajectoryComparison& c : r.rows)
    for (const Eigen::Vector2d& p : c.error) t1 = std::max(t1, p.x()), e1 = std::max(e1, 100 * p.y()), any = true;
  if (!any) return "";
  const int legend_h = 22 * static_cast<int>(r.rows.size()) + 30;
  cv::Mat img(40 + kPanelH + 70 + legend_h, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax{cv::Rect(kLeft, 40, kWidth - kLeft - 30, kPanelH), 0.0, t1, 0.0, e1 * 1.05};
  draw_frame(img, ax, "t - t0 [s]", "ATE error [cm]", "error against the reference over time: " + r.run.filename().string());
  std::vector<std::pair<std::string, cv::Scalar>> items;
  for (const TrajectoryComparison& c : r.rows) {
    if (c.error.empty()) continue;
    std::vector<Eigen::Vector2d> cm;
    for (const Eigen::Vector2d& p : c.error) cm.emplace_back(p.x(), 100 * p.y());
    polyline(img, ax, cm, colour_of(c.file), 1);
    items.push_back({fmt::format("{} (RMSE {:.2f} cm)", c.file, 100 * c.ate_rmse), colour_of(c.file)});
  }
  legend(img, {kLeft + 10, 40 + kPanelH + 60}, items);
  save_png(png, img);
  return png.filename().string();
}

// One series of NEES values per estimator over time, on a log axis with the χ² band of `band` (red) and its dof
// (grey).
struct NeesSeries {
  const std::vector<Eigen::Vector2d>& points;
  std::string label;
  cv::Scalar colour;
};
void nees_panel(cv::Mat& img, int y, double t1, const NeesBlock& band, const std::vector<NeesSeries>& series) {
  double lo = band.lo, hi = band.hi;
  for (const NeesSeries& s : series)
    for (const Eigen::Vector2d& p : s.points)
      if (p.y() > 0) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
  const Axes ax{cv::Rect(kLeft, y, kWidth - kLeft - 30, kPanelH), 0.0, t1, std::floor(std::log10(lo)),
                std::ceil(std::log10(hi)), true};
  draw_frame(img, ax, "t - t0 [s]", "NEES", "");
  hline(img, ax, band.lo, kRed);
  hline(img, ax, band.hi, kRed);
  hline(img, ax, band.dof, kGrey);
  std::vector<std::pair<std::string, cv::Scalar>> items;
  for (const NeesSeries& s : series) {
    for (const Eigen::Vector2d& p : s.points)
      if (p.y() > 0) cv::circle(img, ax.px(p.x(), p.y()), 2, s.colour, -1, cv::LINE_AA);
    items.push_back({s.label, s.colour});
  }
  items.push_back({fmt::format("95 % band of chi2({}) [{:.2f}, {:.2f}], grey: its mean", band.dof, band.lo, band.hi),
                   kRed});
  legend(img, {kLeft + 10, y + kPanelH + 58}, items);
}

std::string filter_png(const RunComparison& r, const std::filesystem::path& png) {
  if (r.differences.empty()) return "";
  double t1 = 1e-3, p1 = 1e-4, a1 = 1e-4;
  for (const FilterDifference& d : r.differences)
    for (const Eigen::Vector3d& s : d.series) t1 = std::max(t1, s.x()), p1 = std::max(p1, 100 * s.y()), a1 = std::max(a1, s.z());
  const bool nees = r.nees.available && !r.nees.pose_series.empty();
  const int panels = nees ? 3 : 2;
  cv::Mat img(40 + panels * (kPanelH + kGap) + 30, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  auto series_panel = [&](int y, int column, double scale, double top_value, const std::string& ylabel,
                          const std::string& title, const std::string& what) {
    const Axes ax{cv::Rect(kLeft, y, kWidth - kLeft - 30, kPanelH), 0.0, t1, 0.0, top_value * 1.05};
    draw_frame(img, ax, "t - t0 [s]", ylabel, title);
    std::vector<std::pair<std::string, cv::Scalar>> items;
    for (const FilterDifference& d : r.differences) {
      std::vector<Eigen::Vector2d> pts;
      for (const Eigen::Vector3d& s : d.series) pts.emplace_back(s.x(), scale * s[column]);
      polyline(img, ax, pts, colour_of(d.smoother), 1);
      items.push_back({fmt::format("fused.tum minus {}: {}", d.smoother, what), colour_of(d.smoother)});
    }
    legend(img, {kLeft + 10, y + kPanelH + 44}, items);
  };
  series_panel(40, 1, 100.0, p1, "|dp| [cm]", "the filter against the smoothers: " + r.run.filename().string(),
               "position difference");
  series_panel(40 + kPanelH + kGap, 2, 1.0, a1, "angle [deg]", "", "attitude difference");
  if (nees) {
    const NeesBlock& b = r.nees.blocks.front();
    nees_panel(img, 40 + 2 * (kPanelH + kGap), t1, b,
               {{r.nees.pose_series,
                 fmt::format("filter pose NEES against batch.tum, covariance P_f - P_s (mean {:.2f}, {:.0f} % inside)",
                             b.mean, 100 * b.inside),
                 kBlue}});
  }
  save_png(png, img);
  return png.filename().string();
}

// The pose NEES of every covariance table against the reference over time (one panel).
std::string truth_nees_png(const RunComparison& r, const std::filesystem::path& png) {
  const TruthNees& n = r.truth_nees;
  if (!n.available) return "";
  double t1 = 1e-3;
  std::vector<NeesSeries> series;
  for (const EstimatorTruthNees& e : n.estimators) {
    if (e.pose_series.empty()) continue;
    for (const Eigen::Vector2d& p : e.pose_series) t1 = std::max(t1, p.x());
    series.push_back({e.pose_series,
                      fmt::format("{} ({}): pose NEES mean {:.2f}, {:.0f} % inside", e.estimator, e.table,
                                  e.blocks[0].mean, 100 * e.blocks[0].inside),
                      e.table == "filter_covariance.csv" ? kGreen
                      : e.table == "batch_covariance.csv" ? kMagenta
                                                          : kOrange});
  }
  cv::Mat img(40 + kPanelH + kGap + 22 * static_cast<int>(series.size()) + 30, kWidth, CV_8UC3,
              cv::Scalar(255, 255, 255));
  text(img, "pose NEES against the reference: " + r.run.filename().string(), {kLeft, 25}, 0.55);
  nees_panel(img, 40, t1, n.estimators.front().blocks[0], series);
  save_png(png, img);
  return png.filename().string();
}

}  // namespace

std::vector<std::string> write_compare_plots(const RunComparison& run, const std::filesystem::path& dir,
                                             const std::string& prefix) {
  std::vector<std::string> out;
  for (const std::string& f : {trajectories_png(run, dir / (prefix + "_trajectories.png")),
                               error_png(run, dir / (prefix + "_error.png")),
                               filter_png(run, dir / (prefix + "_filter_vs_batch.png")),
                               truth_nees_png(run, dir / (prefix + "_nees_truth.png"))})
    if (!f.empty()) out.push_back(f);
  return out;
}

}  // namespace vinav
