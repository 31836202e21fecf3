// trajectory.png: ground truth, VO and fused estimate seen from above, each estimate aligned to the truth as its
// ATE is, the visual outages marked on the truth and at the first estimate after them.
#include "vinav/eval/report/trajectory_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/report/plot_canvas.h"

namespace vinav {

using namespace plot;

namespace {

std::vector<Eigen::Vector2d> xy(const std::vector<StampedPose>& poses) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(poses.size());
  for (const StampedPose& p : poses) out.emplace_back(p.p.x(), p.p.y());
  return out;
}

bool in_outage(Timestamp t, const TrajectoryPlotData& d) {
  for (const auto& [a, b] : d.outages)
    if (t >= a && t <= b) return true;
  return false;
}

/// The estimate aligned to the truth by SE(3); empty when too few poses associate (the ATE's own rule).
std::vector<StampedPose> aligned(const std::vector<StampedPose>& truth, const std::vector<StampedPose>& est,
                                 double* ate_m) {
  if (est.empty()) return {};
  try {
    const AteResult ate = compute_ate(truth, est, AlignMode::SE3, 0.02);
    *ate_m = ate.trans.rmse;
    return apply_alignment(ate.alignment, est);
  } catch (const std::invalid_argument&) {
    return {};
  }
}

}  // namespace

void plot_trajectory_topdown(const std::filesystem::path& png, const TrajectoryPlotData& d) {
  if (d.truth.empty() || (d.vo.empty() && d.fused.empty())) return;
  double ate_vo = 0, ate_fused = 0;
  const std::vector<StampedPose> vo = aligned(d.truth, d.vo, &ate_vo), fused = aligned(d.truth, d.fused, &ate_fused);
  // The truth over the span the run covers.
  Timestamp t0 = std::numeric_limits<Timestamp>::max(), t1 = std::numeric_limits<Timestamp>::min();
  for (const std::vector<StampedPose>* e : {&d.vo, &d.fused})
    if (!e->empty()) t0 = std::min(t0, e->front().t), t1 = std::max(t1, e->back().t);
  std::vector<StampedPose> truth;
  for (const StampedPose& p : d.truth)
    if (p.t >= t0 && p.t <= t1) truth.push_back(p);
  if (truth.empty()) truth = d.truth;

  // Equal scale on both axes, a margin around everything drawn.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  const std::vector<StampedPose>* drawn[] = {&truth, &vo, &fused};
  for (const std::vector<StampedPose>* traj : drawn)
    for (const StampedPose& p : *traj)
      x0 = std::min(x0, p.p.x()), x1 = std::max(x1, p.p.x()), y0 = std::min(y0, p.p.y()), y1 = std::max(y1, p.p.y());
  const int size = 760, left = 80, top = 40, legend_h = 110;
  const double span = std::max({x1 - x0, y1 - y0, 0.05}) * 1.1;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  cv::Mat img(top + size + 60 + legend_h, left + size + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax{cv::Rect(left, top, size, size), cx - span / 2, cx + span / 2, cy - span / 2, cy + span / 2};
  draw_frame(img, ax, "x (m)", "y (m)", d.title);

  // Truth, then its part inside each outage, thick.
  polyline(img, ax, xy(truth), kBlack, 2);
  std::vector<StampedPose> segment;
  auto flush = [&] {
    if (segment.size() > 1) polyline(img, ax, xy(segment), kOrange, 6);
    segment.clear();
  };
  for (const StampedPose& p : truth) {
    if (in_outage(p.t, d))
      segment.push_back(p);
    else
      flush();
  }
  flush();
  polyline(img, ax, xy(vo), kBlue, 1);
  polyline(img, ax, xy(fused), kGreen, 2);
  // The first estimate after each outage: where the VO resumes and the fused estimate is checked.
  for (const auto& [a, b] : d.outages)
    for (const std::vector<StampedPose>* traj : {drawn[1], drawn[2]}) {
      const auto it = std::find_if(traj->begin(), traj->end(), [&](const StampedPose& p) { return p.t > b; });
      if (it != traj->end()) cv::circle(img, ax.px(it->p.x(), it->p.y()), 7, traj == &vo ? kBlue : kGreen, 2, cv::LINE_AA);
    }

  std::vector<std::pair<std::string, cv::Scalar>> items{{"ground truth", kBlack}};
  if (!d.vo.empty())
    items.push_back({vo.empty() ? "VO (too few poses to align)"
                                : fmt::format("VO, SE(3)-aligned to the truth (ATE {:.2f} cm)", 100 * ate_vo),
                     kBlue});
  if (!d.fused.empty())
    items.push_back({fused.empty() ? "fused (too few poses to align)"
                                   : fmt::format("fused at the camera stamps, SE(3)-aligned (ATE {:.2f} cm)",
                                                 100 * ate_fused),
                     kGreen});
  if (!d.outages.empty())
    items.push_back({fmt::format("visual outage ({} window{}) on the truth; circles: first pose after it",
                                 d.outages.size(), d.outages.size() > 1 ? "s" : ""),
                     kOrange});
  legend(img, {left + 10, top + size + 55}, items);
  save_png(png, img);
}

}  // namespace vinav
