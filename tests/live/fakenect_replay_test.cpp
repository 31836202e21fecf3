// KinectSource end to end under fakenect (libfreenect's replay library), in a child process: a synthetic room is
// rendered in the IR camera (exact depth → raw disparity) and the RGB camera, written as a fakenect dump, replayed,
// and the frames, the accelerometer and the metric depth registered by vinav are compared with the truth.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "vinav/sensors/live/device_error.h"
#include "vinav/sensors/live/fakenect_dump.h"
#include "vinav/sensors/live/kinect_source.h"
#include "fakenect_world.h"

namespace vinav::live {
namespace {

constexpr int kFrames = 5;
constexpr double kFrameDt = 1.0 / 30.0;  // as write_fakenect_world records them

std::filesystem::path scratch_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("vinav_fakenect_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

void write_binary(const std::filesystem::path& p, const cv::Mat& m) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(m.data), static_cast<std::streamsize>(m.total() * m.elemSize()));
}
cv::Mat read_binary(const std::filesystem::path& p, int rows, int cols, int type) {
  cv::Mat m(rows, cols, type);
  std::ifstream in(p, std::ios::binary);
  in.read(reinterpret_cast<char*>(m.data), static_cast<std::streamsize>(m.total() * m.elemSize()));
  return in ? m : cv::Mat();
}

// The child: only runs when the parent starts this binary under fakenect with VINAV_FAKENECT_OUT set.
TEST(FakenectChild, DISABLED_ReplayIntoFiles) {
  const char* out_env = std::getenv("VINAV_FAKENECT_OUT");
  if (!out_env) GTEST_SKIP() << "run by FakenectReplay.* in a child process";
  const std::filesystem::path out(out_env);
  HostClock clock;
  KinectOptions options;
  options.queue_capacity = 8;  // nothing is dropped while the child writes files
  // fakenect reads each record from disk as it replays it; on a loaded machine colour can trail depth by more
  // than the 20 ms a real Kinect needs. Pairing is not what this test is about.
  options.max_pair_gap = std::chrono::milliseconds(250);
  KinectSource kinect(options, clock);
  std::ofstream frames(out / "frames.csv");
  int k = 0;
  std::string end_message;
  try {
    KinectFrame f;
    while (true) {
      const KinectSource::Status s = kinect.next(&f, std::chrono::milliseconds(5000));
      ASSERT_NE(s, KinectSource::Status::Timeout) << "fakenect delivered nothing for 5 s";
      if (s == KinectSource::Status::Ended) break;
      write_binary(out / ("depth_" + std::to_string(k) + ".f32"), f.depth);
      write_binary(out / ("bgr_" + std::to_string(k) + ".u8"), f.bgr);
      frames << f.t_rgb << "," << f.t_depth << "," << f.device_rgb << "," << f.device_depth << "\n";
      ++k;
    }
  } catch (const DeviceError& e) {
    end_message = e.what();
    EXPECT_EQ(e.kind(), DeviceError::Kind::Unplugged) << end_message;  // fakenect's end of recording
  }
  EXPECT_NE(end_message.find("stopped delivering"), std::string::npos) << end_message;
  std::vector<KinectAccelSample> accel;
  kinect.take_accel(&accel);
  std::ofstream a(out / "accel.csv");
  a.precision(17);
  for (const auto& s : accel) a << s.t << "," << s.raw[0] << "," << s.raw[1] << "," << s.raw[2] << "," << s.accel.x() << "," << s.accel.y() << "," << s.accel.z() << "\n";
  const KinectStats st = kinect.stats();
  std::ofstream(out / "stats.txt") << st.frames << " " << st.dropped << " " << st.unpaired << "\n";
}

TEST(FakenectReplay, FramesAccelerometerAndRegisteredDepth) {
  if (!test::fakenect_installed())
    GTEST_SKIP() << "fakenect is not installed at " << VINAV_FAKENECT_DIR << " (Debian package libfreenect0.5)";
  const KinectCalibration calib = default_kinect_v1_calibration();
  const std::filesystem::path dump = scratch_dir("dump"), out = scratch_dir("out");
  const test::FakenectWorld world = test::write_fakenect_world(dump, kFrames, calib);
  const std::vector<cv::Mat>& rgb_truth = world.rgb;
  const std::vector<cv::Mat>& depth_truth = world.depth_rgb;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  ASSERT_EQ(test::run_under_fakenect(dump, {self, "--gtest_filter=FakenectChild.DISABLED_ReplayIntoFiles",
                                             "--gtest_also_run_disabled_tests"},
                                     {{"VINAV_FAKENECT_OUT", out.string()}}),
            0)
      << "the fakenect child failed (its output is above)";

  // Frames: all of them, images bit-exact, stamps increasing at the recorded spacing.
  std::ifstream frames(out / "frames.csv");
  std::vector<std::pair<long long, long long>> stamps;
  for (std::string line; std::getline(frames, line);) {
    long long t_rgb = 0, t_depth = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lld", &t_rgb, &t_depth), 2) << line;
    stamps.emplace_back(t_rgb, t_depth);
  }
  std::ifstream stats_file(out / "stats.txt");
  std::string stats_line;
  std::getline(stats_file, stats_line);
  ASSERT_EQ(stamps.size(), static_cast<size_t>(kFrames)) << "frames dropped unpaired: " << stats_line;
  // Stamps are the device's frame times on the host clock: the recorded spacing, less any fall of the offset when
  // a later image arrived faster than the first (never more than the spacing: the offset only leaks up 200 ppm).
  const double span = (stamps.back().second - stamps.front().second) * 1e-9;
  EXPECT_LE(span, (kFrames - 1) * kFrameDt * (1 + 200e-6) + 1e-6);
  EXPECT_GT(span, (kFrames - 1) * kFrameDt - 0.05);
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_NEAR(stamps[k].first - stamps[k].second, 1e6, 1e3);  // colour was exposed 1 ms after depth (device clock)
    if (k > 0) {
      EXPECT_GT(stamps[k].second, stamps[k - 1].second);
    }
    const cv::Mat bgr = read_binary(out / ("bgr_" + std::to_string(k) + ".u8"), 480, 640, CV_8UC3);
    ASSERT_FALSE(bgr.empty());
    EXPECT_EQ(cv::norm(bgr, rgb_truth[k], cv::NORM_INF), 0.0) << "frame " << k;
  }

  // Accelerometer: one reading after each depth image, the counts recorded for that frame, m/s² = counts/819·g.
  std::ifstream accel(out / "accel.csv");
  int n = 0;
  for (std::string line; std::getline(accel, line); ++n) {
    long long t;
    int x, y, z;
    double ax, ay, az;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%d,%d,%d,%lf,%lf,%lf", &t, &x, &y, &z, &ax, &ay, &az), 7) << line;
    ASSERT_LT(n, kFrames);
    EXPECT_EQ(x, test::fakenect_accel_count(n, 0));
    EXPECT_EQ(y, test::fakenect_accel_count(n, 1));
    EXPECT_EQ(z, test::fakenect_accel_count(n, 2));
    // libfreenect's own conversion (freenect_get_mks_accel: counts / 819 times its GRAVITY, 9.80665), pinned here.
    EXPECT_NEAR(ay, test::fakenect_accel_count(n, 1) / 819.0 * 9.80665, 1e-9);
  }
  EXPECT_EQ(n, kFrames);

  // Registered depth against the depth the RGB camera would see, on surfaces (not at depth discontinuities,
  // where splatting a foreground and a background point to one pixel is a matter of which is nearer).
  const Pose T_ir_rgb = calib.T_rgb_ir.inverse();
  std::vector<double> err_in_steps;
  int compared = 0, covered = 0;
  for (int k = 0; k < kFrames; ++k) {
    const cv::Mat d = read_binary(out / ("depth_" + std::to_string(k) + ".f32"), 480, 640, CV_32FC1);
    ASSERT_FALSE(d.empty());
    const cv::Mat& truth = depth_truth[k];
    for (int v = 3; v < 477; ++v)
      for (int u = 3; u < 637; ++u) {
        const double zt = truth.at<float>(v, u);
        if (!(zt > 0.7 && zt < 4.3)) continue;
        // Only where the IR camera, whose field of view is narrower, sees the point.
        const Vec3 x_ir = T_ir_rgb * calib.rgb.backproject(Eigen::Vector2d(u, v), zt);
        const Eigen::Vector2d uv_ir = calib.ir.project(x_ir);
        if (uv_ir.x() < 3 || uv_ir.y() < 3 || uv_ir.x() > 636 || uv_ir.y() > 476) continue;
        float lo = 1e9f, hi = 0.0f;
        for (int dv = -2; dv <= 2; ++dv)
          for (int du = -2; du <= 2; ++du) {
            lo = std::min(lo, truth.at<float>(v + dv, u + du));
            hi = std::max(hi, truth.at<float>(v + dv, u + du));
          }
        if (hi - lo > 0.02 * zt) continue;
        ++compared;
        const double zr = d.at<float>(v, u);
        if (zr <= 0) continue;
        ++covered;
        err_in_steps.push_back(std::abs(zr - zt) / kinect_depth_step(zt, calib));
      }
  }
  ASSERT_GT(compared, 100000);
  std::sort(err_in_steps.begin(), err_in_steps.end());
  const double median = err_in_steps[err_in_steps.size() / 2];
  const double p99 = err_in_steps[err_in_steps.size() * 99 / 100];
  const double within_one =
      static_cast<double>(std::upper_bound(err_in_steps.begin(), err_in_steps.end(), 1.0) - err_in_steps.begin()) /
      err_in_steps.size();
  std::cout << "registered depth vs truth: " << covered << " / " << compared << " pixels covered; |error| in raw steps (|c1|·z²): median "
            << median << ", p99 " << p99 << ", within one step " << within_one << "\n";
  EXPECT_GT(covered, 0.97 * compared);
  EXPECT_LT(median, 0.5);
  EXPECT_GT(within_one, 0.99);
  std::filesystem::remove_all(dump);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace vinav::live
