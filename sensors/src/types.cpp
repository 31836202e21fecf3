// RgbdFrame image loading with size/type checks, and status names.
#include "vinav/sensors/types.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vinav/sensors/errors.h"

namespace vinav {

const char* to_string(PoseMeasurement::Status s) {
  switch (s) {
    case PoseMeasurement::Status::Ok: return "ok";
    case PoseMeasurement::Status::TooFewMatches: return "too_few_matches";
    case PoseMeasurement::Status::TooFewInliers: return "too_few_inliers";
    case PoseMeasurement::Status::Degenerate: return "degenerate";
    case PoseMeasurement::Status::NoDepth: return "no_depth";
    case PoseMeasurement::Status::ImageError: return "image_error";
  }
  return "unknown";
}

namespace {
void check_size(const cv::Mat& m, const std::filesystem::path& path, int w, int h) {
  if (w > 0 && h > 0 && (m.cols != w || m.rows != h))
    throw InputError(path, 0, "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", expected " +
                                  std::to_string(w) + "x" + std::to_string(h));
}
}  // namespace

cv::Mat RgbdFrame::rgb() const {
  if (!std::filesystem::exists(rgb_path)) throw InputError(rgb_path, 0, "colour image not found");
  cv::Mat m = cv::imread(rgb_path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(rgb_path, 0, "colour image failed to decode");
  if (m.depth() != CV_8U || (m.channels() != 3 && m.channels() != 4))
    throw InputError(rgb_path, 0, "colour image must be 8-bit with 3 channels (got type " + std::to_string(m.type()) + ")");
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  check_size(m, rgb_path, expected_width, expected_height);
  return m;
}

cv::Mat RgbdFrame::depth() const {
  if (!std::filesystem::exists(depth_path)) throw InputError(depth_path, 0, "depth image not found");
  cv::Mat m = cv::imread(depth_path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(depth_path, 0, "depth image failed to decode");
  if (m.type() != CV_16UC1)
    throw InputError(depth_path, 0, "depth image must be 16-bit single channel (got type " + std::to_string(m.type()) + ")");
  check_size(m, depth_path, expected_width, expected_height);
  cv::Mat metres;
  m.convertTo(metres, CV_32F, 1.0 / depth_scale);
  return metres;
}

}  // namespace vinav
