// Writes a simulated RGB-D + IMU data set in the TUM layout (see world_dataset.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <stdexcept>

#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/sim/world_dataset.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::sim {
namespace {

std::string tum_stamp(Timestamp t) {  // microsecond stamps as TUM writes them
  char buf[64];
  std::snprintf(buf, sizeof buf, "%lld.%06lld", static_cast<long long>(t / 1000000000LL),
                static_cast<long long>((t % 1000000000LL) / 1000LL));
  return buf;
}

void write_png(const std::filesystem::path& path, const cv::Mat& img, int compression) {
  const std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, compression};
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), img, params);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, std::string("cannot write the image: ") + e.what());
  }
  if (!ok) throw InputError(path, 0, "cannot write the image");
}

}  // namespace

CameraModel simulated_kinect_v1() {
  CameraModel c = tum_fr1_camera("kinect_v1_tum_freiburg1 (simulated)");
  c.frame_disparity_sigma = {0, 0, 0};  // the rendered depth's own error is RenderOptions' (off by default)
  return c;
}

bool SimWorldOptions::IsValid(std::string* error) const {
  // Each member's reason under its name ("camera.fx: ...", "room.margin_m: ...").
  return FieldCheck(error)
      .number("camera_hz", camera_hz, Bounds::open_closed(0, 120))
      .number("groundtruth_hz", groundtruth_hz, Bounds::closed(0, 1000))
      .number("lighting_strength", lighting_strength, Bounds::closed_open(0, 2))
      .integer("t0", t0, 0)
      .integer("png_compression", png_compression, 0, 9)
      .member("camera", camera)
      .member("imu", imu)
      .member("imu_synth", imu_synth)
      .member("path", path)
      .member("room", room)
      .member("render", render)
      .ok();
}

SimWorldResult write_sim_world(const std::filesystem::path& out, const std::vector<Eigen::Vector2d>& waypoints,
                               const SimWorldOptions& options_in, const std::function<void(int, int)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  std::string why;
  if (!options_in.IsValid(&why)) throw std::invalid_argument("simulated world options: " + why);
  SimWorldOptions o = options_in;
  o.path.jitter_seed = o.seed * 7919 + 1;
  o.room.seed = o.seed * 104729 + 3;
  o.imu_synth.seed = o.seed * 1299709 + 5;
  o.imu_synth.t0 = o.t0;

  const RobotTrajectory body(waypoints, o.path);
  SimWorldResult res;
  res.duration_s = body.duration();
  res.min_speed_mps = body.min_speed();
  res.max_speed_mps = body.max_speed();
  std::vector<Eigen::Vector2d> samples;
  for (double t = 0; t <= body.duration(); t += 0.05) {
    const Vec3 p = body.Evaluate(t).p_w;
    if (!samples.empty()) res.path_length_m += (p.head<2>() - samples.back()).norm();
    samples.push_back(p.head<2>());
  }
  const RoomScene scene = make_room_scene(samples, o.room);
  res.scene_boxes = static_cast<int>(scene.boxes.size());
  const Renderer renderer(scene, o.camera, o.render);

  std::error_code ec;
  std::filesystem::create_directories(out / "rgb", ec);
  std::filesystem::create_directories(out / "depth", ec);
  if (!std::filesystem::is_directory(out / "rgb") || !std::filesystem::is_directory(out / "depth"))
    throw InputError(out, 0, "cannot create the output folders rgb/ and depth/");

  // Camera stamps: whole microseconds (as TUM writes them), inside the trajectory.
  std::vector<Timestamp> cam_t;
  for (int k = 0;; ++k) {
    const double s = k / o.camera_hz;
    if (s > body.duration() + 1e-9) break;
    cam_t.push_back(o.t0 + std::llround(s * 1e6) * 1000LL);
  }
  std::mt19937 light_rng(static_cast<std::uint32_t>(o.seed * 2654435761u + 11));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  std::string rgb_txt = "# color images\n# file: 'vinav simulate world'\n# timestamp filename\n";
  std::string depth_txt = "# depth maps\n# file: 'vinav simulate world'\n# timestamp filename\n";
  double render_s = 0, write_s = 0, valid_sum = 0;
  std::future<void> pending;
  for (size_t k = 0; k < cam_t.size(); ++k) {
    const double t = static_cast<double>(cam_t[k] - o.t0) * 1e-9;
    const Pose T_w_c = body.Evaluate(t).pose() * o.T_b_c;
    Lighting light;
    if (o.lighting_changes) {
      light.gain = std::exp(std::clamp(o.lighting_strength * normal(light_rng), -0.7, 0.7));
      light.tint = Vec3(1.0 + 0.04 * normal(light_rng), 1.0, 1.0 + 0.04 * normal(light_rng));
      light.light_scale.resize(scene.lights.size());
      for (double& s : light.light_scale) s = unit(light_rng) < 0.1 ? 0.1 : std::clamp(1.0 + 0.3 * normal(light_rng), 0.3, 1.6);
    }
    const auto t_r = Clock::now();
    RenderedFrame f = renderer.Render(T_w_c, o.seed * 1000003ull + k, light);
    const auto t_w = Clock::now();
    render_s += std::chrono::duration<double>(t_w - t_r).count();
    valid_sum += static_cast<double>(cv::countNonZero(f.depth_u16)) / f.depth_u16.total();
    const std::string name = tum_stamp(cam_t[k]) + ".png";
    // PNG encoding of this frame overlaps the rendering of the next one.
    if (pending.valid()) pending.get();
    write_s += std::chrono::duration<double>(Clock::now() - t_w).count();
    pending = std::async(std::launch::async, [&out, name, bgr = f.bgr, d = f.depth_u16, level = o.png_compression] {
      write_png(out / "rgb" / name, bgr, level);
      write_png(out / "depth" / name, d, level);
    });
    rgb_txt += tum_stamp(cam_t[k]) + " rgb/" + name + "\n";
    depth_txt += tum_stamp(cam_t[k]) + " depth/" + name + "\n";
    if (progress) progress(static_cast<int>(k + 1), static_cast<int>(cam_t.size()));
  }
  if (pending.valid()) {
    const auto t_w = Clock::now();
    pending.get();
    write_s += std::chrono::duration<double>(Clock::now() - t_w).count();
  }
  write_file_atomically(out / "rgb.txt", rgb_txt);
  write_file_atomically(out / "depth.txt", depth_txt);

  // Ground truth on the camera stamps and a regular grid.
  std::set<Timestamp> gt_t(cam_t.begin(), cam_t.end());
  if (o.groundtruth_hz > 0) {
    const Timestamp step = std::llround(1e9 / o.groundtruth_hz);
    const Timestamp end = o.t0 + static_cast<Timestamp>(std::floor(body.duration() * 1e9));
    for (Timestamp t = o.t0; t <= end; t += step) gt_t.insert(t);
  }
  std::vector<StampedPose> gt_c, gt_b;
  for (Timestamp t : gt_t) {
    const KinematicState st = body.Evaluate(static_cast<double>(t - o.t0) * 1e-9);
    const Pose T_w_c = st.pose() * o.T_b_c;
    gt_c.push_back({t, T_w_c.q, T_w_c.p});
    gt_b.push_back({t, st.q_w_b, st.p_w});
  }
  write_tum_trajectory(out / "groundtruth.txt", gt_c, "camera",
                       "vinav simulate world: T_w_c of the colour camera, camera clock");
  write_tum_trajectory(out / "groundtruth_body.tum", gt_b, "imu_body",
                       "vinav simulate world: T_w_b of the IMU body, camera clock");

  std::vector<ImuBiasSample> biases;
  const std::vector<ImuSample> imu = synthesize_imu(body, o.imu, o.imu_synth, &biases);
  write_imu_csv(out / "imu.csv", imu);
  std::string b = "#timestamp [ns],bg_x [rad s^-1],bg_y,bg_z,ba_x [m s^-2],ba_y,ba_z\n";
  char buf[256];
  for (const auto& s : biases) {
    std::snprintf(buf, sizeof buf, "%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", static_cast<long long>(s.t), s.gyro.x(),
                  s.gyro.y(), s.gyro.z(), s.accel.x(), s.accel.y(), s.accel.z());
    b += buf;
  }
  write_file_atomically(out / "imu_biases.csv", b);

  res.frames = static_cast<int>(cam_t.size());
  res.imu_samples = imu.size();
  res.valid_depth_fraction = cam_t.empty() ? 0.0 : valid_sum / cam_t.size();
  res.seconds_render = render_s;
  res.seconds_write = write_s;
  res.seconds_total = std::chrono::duration<double>(Clock::now() - t_start).count();
  return res;
}

}  // namespace vinav::sim
