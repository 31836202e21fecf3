// Test helper: fakenect recordings of a simulated room (rendered in the Kinect's IR camera for the raw disparity and
// in its RGB camera for the colour image), and running a program under fakenect in a child process.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "vinav/sensors/live/fakenect_dump.h"
#include "vinav/sensors/live/kinect_calibration.h"
#include "vinav/sensors/sim/renderer.h"
#include "vinav/sensors/sim/scene.h"

namespace vinav::test {

struct FakenectWorld {
  std::vector<cv::Mat> rgb;          ///< what the colour camera saw (BGR), per frame
  std::vector<cv::Mat> depth_rgb;    ///< exact depth in the colour camera (m), per frame
};

/// IR camera pose at frame k: 1 m above the floor, looking along +x, moving 2 cm and turning 1° per frame.
inline Pose fakenect_ir_pose(int k) {
  Mat3 R_w_c;
  R_w_c.col(0) = Vec3(0, -1, 0);
  R_w_c.col(1) = Vec3(0, 0, -1);
  R_w_c.col(2) = Vec3(1, 0, 0);
  const Quat yaw(Eigen::AngleAxisd(0.0175 * k, Vec3::UnitZ()));
  return Pose(yaw * Quat(R_w_c), Vec3(0.02 * k, 0.01 * k, 1.0));
}

/// The accelerometer counts recorded for frame k (axis 0..2).
inline std::int16_t fakenect_accel_count(int k, int axis) {
  return static_cast<std::int16_t>(axis == 1 ? -819 + 3 * k : 10 * k - 20 * axis);
}

/// Writes `frames` frames at 30 Hz: per frame an accelerometer record, the raw depth 1 ms later, the colour image
/// 1 ms after that. Raw depth is the disparity of the exact IR-camera depth (2047 outside the valid range).
inline FakenectWorld write_fakenect_world(const std::filesystem::path& dump, int frames,
                                          const live::KinectCalibration& calib) {
  const std::vector<Eigen::Vector2d> path{{-0.5, -0.5}, {0.5, 0.5}};
  sim::RoomSceneOptions room;
  room.seed = 3;
  const sim::RoomScene scene = sim::make_room_scene(path, room);
  sim::RenderOptions exact;  // the truth: no noise, no quantisation, no missing pixels
  exact.depth_noise = false;
  exact.disparity_step = 0;
  exact.depth_edges = false;
  exact.grazing_cos_min = 0;
  exact.dropout = 0;
  exact.colour_noise_dn = 0;
  exact.shot_noise = 0;
  const sim::Renderer ir(scene, calib.ir, exact), rgb(scene, calib.rgb, exact);
  FakenectWorld world;
  live::FakenectDumpWriter writer(dump);
  for (int k = 0; k < frames; ++k) {
    const Pose T_w_ir = fakenect_ir_pose(k);
    const sim::RenderedFrame f_ir = ir.Render(T_w_ir, 1);
    const sim::RenderedFrame f_rgb = rgb.Render(T_w_ir * calib.T_rgb_ir.inverse(), 1);
    cv::Mat raw(480, 640, CV_16UC1);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const double z = f_ir.depth_true.at<float>(v, u);
        raw.at<std::uint16_t>(v, u) = (z >= calib.ir.depth_min && z <= calib.ir.depth_max)
                                          ? live::kinect_depth_to_raw(z, calib)
                                          : calib.raw_invalid;
      }
    const double t = 100.0 + k / 30.0;
    // Device stamps as a Kinect counts them (60 MHz), starting near the 32-bit wrap so that the unwrapping is used.
    const auto ticks = [&](double dt) { return static_cast<std::uint32_t>(4294000000.0 + (k / 30.0 + dt) * 60e6); };
    writer.add_accel(t, ticks(0), fakenect_accel_count(k, 0), fakenect_accel_count(k, 1), fakenect_accel_count(k, 2));
    writer.add_depth(t + 0.001, ticks(0.001), raw);
    writer.add_rgb(t + 0.002, ticks(0.002), f_rgb.bgr);
    world.rgb.push_back(f_rgb.bgr);
    world.depth_rgb.push_back(f_rgb.depth_true);
  }
  return world;
}

/// Runs argv under fakenect replaying `dump` (LD_LIBRARY_PATH = the fakenect library folder), with extra
/// environment variables; returns the exit status, -1 after a timeout (the child is killed), -2 on a signal.
inline int run_under_fakenect(const std::filesystem::path& dump, const std::vector<std::string>& argv,
                              const std::vector<std::pair<std::string, std::string>>& env = {},
                              std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("LD_LIBRARY_PATH", VINAV_FAKENECT_DIR, 1);
    ::setenv("FAKENECT_PATH", dump.c_str(), 1);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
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

inline bool fakenect_installed() {
  return std::filesystem::exists(std::filesystem::path(VINAV_FAKENECT_DIR) / "libfreenect.so.0.5");
}

}  // namespace vinav::test
