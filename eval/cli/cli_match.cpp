// `vinav match`: features and matches on two frames in the form of the paper's Tables 1/2, RANSAC inliers when
// depth is given, and a side-by-side match image.
#include <cstdio>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_command.h"
#include "commands.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/report/match_pair.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/camera.h"

namespace vinav::cli {
namespace {

struct MatchCliOptions {
  std::string rgb1, rgb2, depth1, depth2, camera, out;
  std::string method = "default";
  std::string versus = "sift";  ///< second column of the table; "none" for one column
  std::string preprocessing = "auto";
  int max_features = 0;         ///< 0 = the detector's default cap
  double ratio = 0.8;
  bool mutual = false;
  bool quiet = false;
};

cv::Mat read_colour(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error("cannot read image '" + path + "' (missing or not an image)");
  return m;
}

cv::Mat read_depth(const std::string& path, const CameraModel& cam, const cv::Size& expected) {
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw std::runtime_error("cannot read depth image '" + path + "'");
  if (raw.channels() != 1 || (raw.depth() != CV_16U && raw.depth() != CV_32F))
    throw std::runtime_error("depth image '" + path + "' must be 16-bit or float single-channel");
  if (raw.size() != expected)
    throw std::runtime_error("depth image '" + path + "' is " + std::to_string(raw.cols) + "x" +
                             std::to_string(raw.rows) + ", its colour image " + std::to_string(expected.width) + "x" +
                             std::to_string(expected.height));
  cv::Mat m;
  raw.convertTo(m, CV_32F, raw.depth() == CV_16U ? 1.0 / cam.depth_scale : 1.0);
  return m;
}

using Column = MatchPairResult;

Column run_method(const MatchCliOptions& o, const std::string& method, const cv::Mat& im1, const cv::Mat& im2,
                  const cv::Mat& d1, const cv::Mat& d2, const CameraModel& cam) {
  MatchPairOptions mo;
  mo.method = method;
  mo.preprocessing = o.preprocessing;
  mo.max_features = o.max_features;
  mo.ratio = o.ratio;
  mo.mutual = o.mutual;
  return match_image_pair(mo, im1, im2, d1, d2, cam);
}

std::string fmt_change(double ours, double theirs) {
  if (theirs == 0) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f %%", 100.0 * (ours - theirs) / theirs);
  return buf;
}

void print_table(const std::vector<Column>& cols) {
  auto row = [&](const std::string& label, auto value, const char* fmt) {
    std::printf("%-28s", label.c_str());
    std::vector<double> v;
    for (const auto& c : cols) {
      const double x = value(c);
      v.push_back(x);
      char buf[32];
      std::snprintf(buf, sizeof buf, fmt, x);
      std::printf("%16s", buf);
    }
    if (cols.size() == 2) std::printf("%14s", fmt_change(v[0], v[1]).c_str());
    std::printf("\n");
  };
  std::printf("%-28s", "");
  for (const auto& c : cols) std::printf("%16s", c.name.c_str());
  if (cols.size() == 2) std::printf("%14s", "change");
  std::printf("\n");
  row("feature points, image 1", [](const Column& c) { return double(c.a.keypoints.size()); }, "%.0f");
  row("feature points, image 2", [](const Column& c) { return double(c.b.keypoints.size()); }, "%.0f");
  row("matches", [](const Column& c) { return double(c.matches.size()); }, "%.0f");
  if (cols[0].has_ransac) {
    row("matches with depth", [](const Column& c) { return double(c.with_depth); }, "%.0f");
    row("RANSAC inliers", [](const Column& c) { return double(c.ransac.measurement.inliers); }, "%.0f");
    row("inlier ratio", [](const Column& c) { return c.matches.empty() ? 0.0 : double(c.ransac.measurement.inliers) / c.matches.size(); }, "%.3f");
  }
  row("time detect (ms, 2 images)", [](const Column& c) { return c.a.ms_detect + c.b.ms_detect; }, "%.1f");
  row("time describe (ms, 2 images)", [](const Column& c) { return c.a.ms_describe + c.b.ms_describe; }, "%.1f");
  row("time match (ms)", [](const Column& c) { return c.ms_match; }, "%.1f");
  if (cols[0].has_ransac) row("time RANSAC (ms)", [](const Column& c) { return c.ms_ransac; }, "%.1f");
  row("time total (ms)", [](const Column& c) { return c.ms_total(); }, "%.1f");
  for (const auto& c : cols)
    if (c.has_ransac && c.ransac.measurement.status != PoseMeasurement::Status::Ok)
      std::printf("%s: RANSAC failed: %s\n", c.name.c_str(), c.ransac.measurement.reason.c_str());
  for (const auto& c : cols)
    if (c.has_ransac && c.ransac.measurement.status == PoseMeasurement::Status::Ok) {
      const Pose& T = c.ransac.T_ref_cur;
      std::printf("%s: T_1_2 translation [%.4f %.4f %.4f] m, rotation %.3f deg, inlier RMSE %.2f mm\n", c.name.c_str(),
                  T.p.x(), T.p.y(), T.p.z(), so3_log(T.q).norm() * 180.0 / M_PI, 1000.0 * c.ransac.rmse_m);
    }
}

void write_match_image(const std::string& path, const cv::Mat& im1, const cv::Mat& im2, const Column& c) {
  cv::Mat canvas;
  cv::hconcat(im1, im2, canvas);
  const int w = im1.cols;
  for (size_t i = 0; i < c.matches.size(); ++i) {
    const cv::Point2f p = c.a.keypoints[c.matches[i].queryIdx].pt;
    const cv::Point2f q = c.b.keypoints[c.matches[i].trainIdx].pt + cv::Point2f(static_cast<float>(w), 0);
    const bool inlier = c.has_ransac && i < c.ransac.inlier.size() && c.ransac.inlier[i];
    const cv::Scalar colour = !c.has_ransac ? cv::Scalar(0, 255, 255) : inlier ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255);
    cv::line(canvas, p, q, colour, 1, cv::LINE_AA);
    cv::circle(canvas, p, 2, colour, 1, cv::LINE_AA);
    cv::circle(canvas, q, 2, colour, 1, cv::LINE_AA);
  }
  const std::string caption = c.name + ": " + std::to_string(c.matches.size()) + " matches" +
                              (c.has_ransac ? ", " + std::to_string(c.ransac.measurement.inliers) + " inliers (green)" : "");
  cv::putText(canvas, caption, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  std::vector<uchar> png;
  if (!cv::imencode(".png", canvas, png)) throw std::runtime_error("cannot encode the match image");
  write_file_atomically(path, std::string(png.begin(), png.end()));
}

void run_match(const MatchCliOptions& o) {
  if (o.depth1.empty() != o.depth2.empty()) throw std::invalid_argument("give both --depth1 and --depth2, or neither");
  if (!(o.ratio > 0 && o.ratio <= 1)) throw std::invalid_argument("--ratio must be in (0, 1]");
  // TUM fr1 colour camera when no --camera is given.
  const CameraModel cam = o.camera.empty() ? tum_fr1_camera("tum_fr1 (built in)") : load_camera(o.camera);
  const cv::Mat im1 = read_colour(o.rgb1), im2 = read_colour(o.rgb2);
  cv::Mat d1, d2;
  if (!o.depth1.empty()) {
    d1 = read_depth(o.depth1, cam, im1.size());
    d2 = read_depth(o.depth2, cam, im2.size());
  }
  if (!o.quiet)
    std::cerr << "vinav match: " << o.rgb1 << " (" << im1.cols << "x" << im1.rows << ") vs " << o.rgb2
              << (d1.empty() ? ", no depth" : ", with depth, camera " + cam.name) << "\n";
  std::vector<Column> cols;
  cols.push_back(run_method(o, o.method, im1, im2, d1, d2, cam));
  if (o.versus != "none" && o.versus != o.method) {
    if (!o.quiet) std::cerr << "vinav match: comparing with " << o.versus << "\n";
    cols.push_back(run_method(o, o.versus, im1, im2, d1, d2, cam));
  }
  print_table(cols);
  if (!o.out.empty()) {
    write_match_image(o.out, im1, im2, cols[0]);
    if (!o.quiet) std::cerr << "vinav match: wrote " << o.out << "\n";
  }
}

}  // namespace

void add_match_command(CLI::App& app) {
  const auto [cmd, o] = add_command<MatchCliOptions>(
      app, "match", run_match,
      "Detect, describe and match features on two frames; print the paper's Table 1/2 form (feature points, matches,\n"
      "time per stage) beside a second method (--versus, cv::SIFT by default), RANSAC inliers of the rigid motion when\n"
      "both depth images are given, and write a side-by-side match image (--out).\n"
      "Example: vinav match a.png b.png --depth1 da.png --depth2 db.png --camera config/cameras/tum_fr1.yaml --out m.png");
  cmd->add_option("rgb1", o->rgb1, "first colour image (PNG/JPEG)")->required()->check(CLI::ExistingFile);
  cmd->add_option("rgb2", o->rgb2, "second colour image")->required()->check(CLI::ExistingFile);
  cmd->add_option("--depth1", o->depth1, "depth image of the first frame (16-bit PNG, scaled by the camera's depth_scale)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--depth2", o->depth2, "depth image of the second frame")->check(CLI::ExistingFile);
  cmd->add_option("--camera", o->camera, "camera file (config/cameras/*.yaml); default: TUM fr1 intrinsics")
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", o->method, "default | paper | radial | sift | orb")->capture_default_str();
  cmd->add_option("--versus", o->versus, "second column: a method name, or none")->capture_default_str();
  cmd->add_option("--preprocessing", o->preprocessing, "auto | grey | E | H | C_lambda (vinav's extractors)")
      ->capture_default_str();
  cmd->add_option("--max-features", o->max_features, "cap on keypoints per image (0 = the method's default)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--ratio", o->ratio, "Lowe's ratio test (1 disables)")->capture_default_str();
  cmd->add_flag("--mutual", o->mutual, "keep only mutual best matches");
  cmd->add_option("--out", o->out, "write the side-by-side match image of --method here (PNG)");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
}

}  // namespace vinav::cli
