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
#include "vinav/sensors/sim/renderer.h"
#include "vinav/sensors/sim/scene.h"

namespace vinav::live {
namespace {

constexpr int kFrames = 5;
constexpr double kFrameDt = 1.0 / 30.0;

std::int16_t accel_count(int k, int axis) { return static_cast<std::int16_t>(axis == 1 ? -819 + 3 * k : 10 * k - 20 * axis); }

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

/// Runs this test binary's child test under fakenect; returns its exit status (-1 on timeout).
int run_child(const std::filesystem::path& dump, const std::filesystem::path& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("LD_LIBRARY_PATH", VINAV_FAKENECT_DIR, 1);
    ::setenv("FAKENECT_PATH", dump.c_str(), 1);
    ::setenv("VINAV_FAKENECT_OUT", out.c_str(), 1);
    std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    ::execl(exe.c_str(), exe.c_str(), "--gtest_filter=FakenectChild.DISABLED_ReplayIntoFiles",
            "--gtest_also_run_disabled_tests", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
}

/// IR camera pose at frame k: 1 m above the floor, looking along +x, moving 2 cm and turning 1° per frame.
Pose ir_pose(int k) {
  Mat3 R_w_c;
  R_w_c.col(0) = Vec3(0, -1, 0);
  R_w_c.col(1) = Vec3(0, 0, -1);
  R_w_c.col(2) = Vec3(1, 0, 0);
  const Quat yaw(Eigen::AngleAxisd(0.0175 * k, Vec3::UnitZ()));
  return Pose(yaw * Quat(R_w_c), Vec3(0.02 * k, 0.01 * k, 1.0));
}

TEST(FakenectReplay, FramesAccelerometerAndRegisteredDepth) {
  if (!std::filesystem::exists(std::filesystem::path(VINAV_FAKENECT_DIR) / "libfreenect.so.0.5"))
    GTEST_SKIP() << "fakenect is not installed at " << VINAV_FAKENECT_DIR << " (Debian package libfreenect0.5)";
  const KinectCalibration calib = default_kinect_v1_calibration();
  const std::vector<Eigen::Vector2d> path{{-0.5, -0.5}, {0.5, 0.5}};
  sim::RoomSceneOptions room;
  room.seed = 3;
  const sim::RoomScene scene = sim::make_room_scene(path, room);
  sim::RenderOptions exact;  // the IR camera's truth: no noise, no quantisation, no missing pixels
  exact.depth_noise = false;
  exact.disparity_step = 0;
  exact.depth_edges = false;
  exact.grazing_cos_min = 0;
  exact.dropout = 0;
  exact.colour_noise_dn = 0;
  exact.shot_noise = 0;
  const sim::Renderer ir(scene, calib.ir, exact), rgb(scene, calib.rgb, exact);

  const std::filesystem::path dump = scratch_dir("dump"), out = scratch_dir("out");
  std::vector<cv::Mat> rgb_truth, depth_truth;
  {
    FakenectDumpWriter writer(dump);
    for (int k = 0; k < kFrames; ++k) {
      const Pose T_w_ir = ir_pose(k);
      const sim::RenderedFrame f_ir = ir.Render(T_w_ir, 1);
      const sim::RenderedFrame f_rgb = rgb.Render(T_w_ir * calib.T_rgb_ir.inverse(), 1);
      cv::Mat raw(480, 640, CV_16UC1);
      for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u) {
          const double z = f_ir.depth_true.at<float>(v, u);
          raw.at<std::uint16_t>(v, u) = (z >= calib.ir.depth_min && z <= calib.ir.depth_max)
                                            ? kinect_depth_to_raw(z, calib) : calib.raw_invalid;
        }
      const double t = 100.0 + k * kFrameDt;
      writer.add_accel(t, 1000u * k, accel_count(k, 0), accel_count(k, 1), accel_count(k, 2));
      writer.add_depth(t + 0.001, 1000u * k, raw);
      writer.add_rgb(t + 0.002, 1000u * k + 1, f_rgb.bgr);
      rgb_truth.push_back(f_rgb.bgr);
      depth_truth.push_back(f_rgb.depth_true);
    }
  }
  ASSERT_EQ(run_child(dump, out), 0) << "the fakenect child failed (its output is above)";

  // Frames: all of them, images bit-exact, host stamps increasing at the recorded spacing.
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
  // fakenect sleeps to keep the recorded spacing (it can only be slower, never faster, on a loaded machine).
  EXPECT_GT((stamps.back().second - stamps.front().second) * 1e-9, (kFrames - 1) * kFrameDt - 0.005);
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_GE(stamps[k].first, stamps[k].second);  // colour was recorded 1 ms after depth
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
    EXPECT_EQ(x, accel_count(n, 0));
    EXPECT_EQ(y, accel_count(n, 1));
    EXPECT_EQ(z, accel_count(n, 2));
    EXPECT_NEAR(ay, accel_count(n, 1) / 819.0 * 9.80665, 1e-9);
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
