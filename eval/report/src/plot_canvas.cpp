// Line plots on a PNG canvas with OpenCV (see plot_canvas.h).
#include "vinav/eval/report/plot_canvas.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"

namespace vinav::plot {

const cv::Scalar kBlack(0, 0, 0), kGrey(170, 170, 170), kLightGrey(225, 225, 225), kBlue(200, 90, 20),
    kRed(30, 30, 210), kGreen(40, 150, 40), kMagenta(160, 40, 160), kOrange(0, 140, 255);

cv::Point Axes::px(double x, double y) const {
  const double yy = log_y ? std::log10(std::max(y, 1e-300)) : y;
  const double u = (x - x0) / (x1 - x0), v = (yy - y0) / (y1 - y0);
  return {area.x + static_cast<int>(std::lround(u * area.width)),
          area.y + area.height - static_cast<int>(std::lround(v * area.height))};
}

double nice_step(double span, int target) {
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double raw = span / target, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& c, int thickness) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

namespace {
std::string tick_label(double v) {
  if (std::abs(v) >= 1000 || (std::abs(v) < 0.01 && v != 0.0)) return fmt::format("{:g}", v);
  return fmt::format("{:g}", std::round(v * 1000.0) / 1000.0);
}
}  // namespace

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

void polyline(cv::Mat& img, const Axes& ax, const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& c, int w) {
  if (pts.size() < 2) return;
  std::vector<cv::Point> p;
  p.reserve(pts.size());
  for (const auto& q : pts) p.push_back(ax.px(q.x(), q.y()));
  cv::polylines(img, p, false, c, w, cv::LINE_AA);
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


void hline(cv::Mat& img, const Axes& ax, double y, const cv::Scalar& c, int w) {
  cv::line(img, ax.px(ax.x0, y), ax.px(ax.x1, y), c, w, cv::LINE_AA);
}

}  // namespace vinav::plot
