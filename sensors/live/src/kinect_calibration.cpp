// Kinect v1 default calibration, raw ↔ metric depth, and depth-to-RGB registration by z-buffered splatting.
#include "vinav/sensors/live/kinect_calibration.h"

#include <cmath>
#include <vector>

#include "vinav/sensors/field_check.h"

namespace vinav::live {

KinectCalibration default_kinect_v1_calibration() {
  KinectCalibration c;
  c.ir.name = "kinect_v1_ir";
  c.ir.fx = 5.9421434211923247e+02;
  c.ir.fy = 5.9104053696870778e+02;
  c.ir.cx = 3.3930780975300314e+02;
  c.ir.cy = 2.4273913761751615e+02;
  c.ir.depth_scale = 1000.0;
  c.rgb.name = "kinect_v1_rgb";
  c.rgb.fx = 5.2921508098293293e+02;
  c.rgb.fy = 5.2556393630057437e+02;
  c.rgb.cx = 3.2894272028759258e+02;
  c.rgb.cy = 2.6748068171871557e+02;
  c.rgb.depth_scale = 5000.0;  // what the recorder writes (TUM)
  Mat3 R;
  R << 9.9984628826577793e-01, 1.2635359098409581e-03, -1.7487233004436643e-02,  //
      -1.4779096108364480e-03, 9.9992385683542895e-01, -1.2251380107679535e-02,  //
      1.7470421412464927e-02, 1.2275341476520762e-02, 9.9977202419716948e-01;
  // The published matrix is orthonormal to ~1e-5; project it onto SO(3) so Pose holds an exact rotation.
  c.T_rgb_ir = Pose(Quat(R).normalized(), Vec3(1.9985242312092553e-02, -7.4423738761617583e-04, -1.0916736334336222e-02));
  return c;
}

bool KinectCalibration::IsValid(std::string* error) const {
  const bool rigid = T_rgb_ir.p.allFinite() && std::abs(T_rgb_ir.q.norm() - 1.0) <= 1e-9;
  return FieldCheck(error)
      .member("ir", ir)
      .member("rgb", rgb)
      .rule("ir", ir.width == 640 && ir.height == 480, "must be 640x480 (the Kinect v1 depth image)")
      .member("", disparity)  // disparity_c0, disparity_c1: DisparityModel's rule
      .integer("raw_invalid", raw_invalid, 1, 2047)
      .rule("T_rgb_ir", rigid, "is not a rigid transform")
      .ok();
}

double kinect_raw_to_depth(std::uint16_t raw, const KinectCalibration& c) {
  if (raw >= c.raw_invalid) return 0.0;
  const double inv = c.disparity.c0 + c.disparity.c1 * raw;
  if (!(inv > 0.0)) return 0.0;
  const double z = 1.0 / inv;
  return (z >= c.ir.depth_min && z <= c.ir.depth_max) ? z : 0.0;
}

std::uint16_t kinect_depth_to_raw(double z, const KinectCalibration& c) {
  const double raw = std::round((1.0 / z - c.disparity.c0) / c.disparity.c1);
  if (!(raw >= 0.0)) return 0;
  return static_cast<std::uint16_t>(std::min<double>(raw, c.raw_invalid - 1));
}

cv::Mat register_kinect_depth(const cv::Mat& raw, const KinectCalibration& c) {
  CV_Assert(raw.type() == CV_16UC1 && raw.cols == c.ir.width && raw.rows == c.ir.height);
  // Lookup of metres per raw value: 2048 entries, built per call (cheap against 307k pixels).
  std::vector<float> metres(2048);
  for (int r = 0; r < 2048; ++r) metres[r] = static_cast<float>(kinect_raw_to_depth(static_cast<std::uint16_t>(r), c));
  const Mat3 R = c.T_rgb_ir.q.toRotationMatrix();
  const Vec3 t = c.T_rgb_ir.p;
  cv::Mat out(c.rgb.height, c.rgb.width, CV_32FC1, cv::Scalar(0));
  for (int v = 0; v < raw.rows; ++v) {
    const std::uint16_t* row = raw.ptr<std::uint16_t>(v);
    const double y_n = (v - c.ir.cy) / c.ir.fy;
    for (int u = 0; u < raw.cols; ++u) {
      const float z = row[u] < metres.size() ? metres[row[u]] : 0.0f;
      if (z <= 0.0f) continue;
      const Vec3 x_ir((u - c.ir.cx) / c.ir.fx * z, y_n * z, z);
      const Vec3 x_rgb = R * x_ir + t;
      if (x_rgb.z() <= 0.0) continue;
      const int ur = static_cast<int>(std::lround(c.rgb.fx * x_rgb.x() / x_rgb.z() + c.rgb.cx));
      const int vr = static_cast<int>(std::lround(c.rgb.fy * x_rgb.y() / x_rgb.z() + c.rgb.cy));
      if (ur < 0 || vr < 0 || ur >= out.cols || vr >= out.rows) continue;
      float& dst = out.at<float>(vr, ur);
      const float zr = static_cast<float>(x_rgb.z());
      if (dst == 0.0f || zr < dst) dst = zr;
    }
  }
  return out;
}

}  // namespace vinav::live
