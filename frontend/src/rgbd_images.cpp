// Decoding of an RgbdFrame's colour and depth images, with the size and type checks the contract promises.
#include "vinav/frontend/rgbd_images.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vinav/sensors/errors.h"

namespace vinav {

namespace {
void check_size(const cv::Mat& m, const std::filesystem::path& path, int w, int h) {
  if (w > 0 && h > 0 && (m.cols != w || m.rows != h))
    throw InputError(path, 0, "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", expected " +
                                  std::to_string(w) + "x" + std::to_string(h));
}
}  // namespace

cv::Mat load_rgb(const RgbdFrame& frame) {
  if (!std::filesystem::exists(frame.rgb_path)) throw InputError(frame.rgb_path, 0, "colour image not found");
  cv::Mat m = cv::imread(frame.rgb_path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(frame.rgb_path, 0, "colour image failed to decode");
  if (m.depth() != CV_8U || (m.channels() != 3 && m.channels() != 4))
    throw InputError(frame.rgb_path, 0, "colour image must be 8-bit with 3 channels (got type " + std::to_string(m.type()) + ")");
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  check_size(m, frame.rgb_path, frame.expected_width, frame.expected_height);
  return m;
}

cv::Mat load_depth(const RgbdFrame& frame) {
  if (!std::filesystem::exists(frame.depth_path)) throw InputError(frame.depth_path, 0, "depth image not found");
  cv::Mat m = cv::imread(frame.depth_path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(frame.depth_path, 0, "depth image failed to decode");
  if (m.type() != CV_16UC1)
    throw InputError(frame.depth_path, 0, "depth image must be 16-bit single channel (got type " + std::to_string(m.type()) + ")");
  check_size(m, frame.depth_path, frame.expected_width, frame.expected_height);
  cv::Mat metres;
  m.convertTo(metres, CV_32F, 1.0 / frame.depth_scale);
  return metres;
}

}  // namespace vinav
