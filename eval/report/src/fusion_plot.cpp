// The fusion run's filter plot (filter.png): NIS per epoch against its χ² band, the fading factors, and the
// position sigmas over time — what a reader of filter.csv would otherwise plot by hand.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "vinav/eval/report/plot_canvas.h"
#include "vinav/estimation/nees.h"
#include "vinav/eval/report/fusion_plot.h"

namespace vinav {

using namespace plot;

void plot_filter_epochs(const std::filesystem::path& png, const std::vector<EpochReport>& epochs,
                        const std::string& title) {
  std::map<int, int> dof_count;
  for (const EpochReport& r : epochs)
    if (r.dof > 0) ++dof_count[r.dof];
  if (dof_count.empty()) return;  // nothing was measured: no plot
  const int dof = std::max_element(dof_count.begin(), dof_count.end(),
                                   [](const auto& a, const auto& b) { return a.second < b.second; })->first;
  const double t0 = epochs.front().t * 1e-9, t1 = std::max(epochs.back().t * 1e-9, t0 + 1e-3);
  auto t_of = [&](const EpochReport& r) { return r.t * 1e-9 - t0; };
  const int width = 1100, panel_h = 230, left = 80;
  const int gap = 95;  // between panels: tick labels, then the legend
  cv::Mat img(40 + 3 * panel_h + 2 * gap + 90, width, CV_8UC3, cv::Scalar(255, 255, 255));

  // 1. NIS, log scale, with the 95 % band of χ²(dof).
  const Chi2Band band = chi2_band_of_mean(dof);
  const double lo = band.lo, hi = band.hi;
  double nis_min = lo, nis_max = hi;
  for (const EpochReport& r : epochs)
    if (r.dof > 0 && std::isfinite(r.nis) && r.nis > 0) nis_min = std::min(nis_min, r.nis), nis_max = std::max(nis_max, r.nis);
  Axes a1{cv::Rect(left, 40, width - left - 30, panel_h), 0.0, t1 - t0, std::floor(std::log10(std::max(nis_min, 1e-3))),
          std::ceil(std::log10(std::min(nis_max, 1e12))), true};
  draw_frame(img, a1, "", "NIS", title);
  hline(img, a1, lo, kRed);
  hline(img, a1, hi, kRed);
  hline(img, a1, static_cast<double>(dof), kGreen);
  for (const EpochReport& r : epochs) {
    if (r.dof <= 0 || !(r.nis > 0)) continue;
    const cv::Scalar c = r.outcome == EpochReport::Outcome::Rejected        ? kRed
                         : r.outcome == EpochReport::Outcome::HuberWeighted ? kOrange
                                                                            : kBlue;
    cv::circle(img, a1.px(t_of(r), r.nis), 2, c, -1, cv::LINE_AA);
  }
  legend(img, {a1.area.x + 10, a1.area.y + a1.area.height + 44},
         {{fmt::format("NIS per epoch ({}-D; orange: down-weighted, red: rejected)", dof), kBlue},
          {fmt::format("95 % band of chi2({}) [{:.2f}, {:.2f}], green: its mean", dof, lo, hi), kRed}});

  // 2. Fading factors.
  double lam_max = 1.0;
  for (const EpochReport& r : epochs) lam_max = std::max(lam_max, r.lambdas.maxCoeff());
  const int y2 = 40 + panel_h + gap;
  Axes a2{cv::Rect(left, y2, width - left - 30, panel_h), 0.0, t1 - t0, 0.9, std::max(lam_max * 1.05, 1.5)};
  draw_frame(img, a2, "", "lambda", "");
  const cv::Scalar lam_colour[3] = {kBlue, kGreen, kMagenta};
  const char* lam_name[3] = {"lambda pose (single mode: the one factor)", "lambda velocity", "lambda bias"};
  for (int g = 0; g < 3; ++g) {
    std::vector<Eigen::Vector2d> pts;
    for (const EpochReport& r : epochs)
      if (r.dof > 0) pts.emplace_back(t_of(r), r.lambdas[g]);
    polyline(img, a2, pts, lam_colour[g], 1);
  }
  legend(img, {a2.area.x + 10, a2.area.y + a2.area.height + 44},
         {{lam_name[0], lam_colour[0]}, {lam_name[1], lam_colour[1]}});
  legend(img, {a2.area.x + 480, a2.area.y + a2.area.height + 44}, {{lam_name[2], lam_colour[2]}});

  // 3. Position sigmas after each epoch, cm.
  double s_max = 0.0;
  for (const EpochReport& r : epochs) s_max = std::max(s_max, 100.0 * r.sigmas.head<3>().maxCoeff());
  const int y3 = y2 + panel_h + gap;
  Axes a3{cv::Rect(left, y3, width - left - 30, panel_h), 0.0, t1 - t0, 0.0, std::max(s_max * 1.05, 1e-3)};
  draw_frame(img, a3, "t - t0 [s]", "sigma p [cm]", "");
  const cv::Scalar axis_colour[3] = {kRed, kGreen, kBlue};
  for (int i = 0; i < 3; ++i) {
    std::vector<Eigen::Vector2d> pts;
    for (const EpochReport& r : epochs) pts.emplace_back(t_of(r), 100.0 * r.sigmas[i]);
    polyline(img, a3, pts, axis_colour[i], 1);
  }
  for (int i = 0; i < 3; ++i)
    legend(img, {a3.area.x + 10 + 270 * i, a3.area.y + a3.area.height + 66},
           {{fmt::format("sigma {} after each epoch", "xyz"[i]), axis_colour[i]}});
  save_png(png, img);
}

}  // namespace vinav
