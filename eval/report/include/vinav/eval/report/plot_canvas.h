// Line plots on a white PNG canvas with OpenCV: data-to-pixel axes (optionally log y), grid, ticks, labels,
// polylines, legends; shared by the 2-D SLAM study plots and the fusion run's filter plot.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace vinav::plot {

extern const cv::Scalar kBlack, kGrey, kLightGrey, kBlue, kRed, kGreen, kMagenta, kOrange;

/// Maps data coordinates to pixels inside a plot rectangle; y up. Optional log10 y (y0, y1 are then exponents).
struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  bool log_y = false;
  cv::Point px(double x, double y) const;
};

/// A round tick spacing giving about `target` ticks over span.
double nice_step(double span, int target);
void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, const cv::Scalar& c = kBlack,
          int thickness = 1);
/// Grid, ticks and tick labels, the frame, the axis labels and the title (above the area).
void draw_frame(cv::Mat& img, const Axes& ax, const std::string& xlabel, const std::string& ylabel,
                const std::string& title);
void polyline(cv::Mat& img, const Axes& ax, const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& c, int w = 1);
/// A horizontal line across the axes at data value y.
void hline(cv::Mat& img, const Axes& ax, double y, const cv::Scalar& c, int w = 1);
/// One line per item, a short stroke in its colour then its text, downwards from `at`.
void legend(cv::Mat& img, cv::Point at, const std::vector<std::pair<std::string, cv::Scalar>>& items);
/// Encodes and writes atomically; InputError when encoding fails.
void save_png(const std::filesystem::path& png, const cv::Mat& img);

}  // namespace vinav::plot
