// A complete simulated RGB-D + IMU data set on disk: a robot path through a furnished room, rendered Kinect
// frames in the TUM layout, the camera ground truth, and the IMU log (EuRoC CSV) with its true biases.
//
// Layout written to the output folder (read by load_tum_dataset / `vinav run --dataset`):
//   rgb/<t>.png, depth/<t>.png (16-bit, scale 5000), rgb.txt, depth.txt   TUM layout, stamps in the camera clock
//   groundtruth.txt        T_w_c of the colour camera at the camera stamps and on a 100 Hz grid (TUM format)
//   groundtruth_body.tum   T_w_b of the IMU body on the same stamps
//   imu.csv                EuRoC `timestamp[ns],wx,wy,wz,ax,ay,az`, IMU clock (t_imu = t_cam + td)
//   imu_biases.csv         `timestamp[ns],bgx,bgy,bgz,bax,bay,baz`, the true biases of every IMU sample
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/imu_params.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/renderer.h"
#include "vinav/sensors/sim/scene.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav::sim {

/// A real Kinect v1 calibration (TUM Freiburg 1 colour camera: fx 517.306, fy 516.469, cx 318.643,
/// cy 255.314, k1..k3 0.262383 −0.953104 −0.005358 0.002628 1.163314), depth scale 5000, 0.5-4.5 m.
CameraModel simulated_kinect_v1();

struct SimWorldOptions {
  double camera_hz = 1.0;                ///< the paper: 1 Hz; 30 Hz for a Kinect-rate run
  double groundtruth_hz = 100.0;         ///< extra ground-truth grid besides the camera stamps
  std::uint64_t seed = 1;                ///< everything random (room, jitter, noise, lighting) follows from it
  bool lighting_changes = false;         ///< vary gain, tint and each light between frames
  double lighting_strength = 0.2;        ///< σ of the log gain per frame when lighting changes
  Timestamp t0 = 1700000000LL * 1000000000LL;  ///< camera-clock stamp of the first frame, ns
  CameraModel camera = simulated_kinect_v1();
  ImuNoiseParams imu = xsens_mti_noise();
  ImuSynthOptions imu_synth;             ///< rate, td, which noise terms; seed and t0 are set from the above
  Pose T_b_c = default_T_b_c();          ///< camera optical frame in the IMU body
  RobotPathOptions path;                 ///< speed, duration, jitter; jitter_seed is set from seed
  RoomSceneOptions room;                 ///< seed is set from seed
  RenderOptions render;
  int png_compression = 1;               ///< zlib level of the PNGs (1: fast, files ~1.5x level 9)
  bool IsValid(std::string* error) const;
};

struct SimWorldResult {
  int frames = 0;
  std::size_t imu_samples = 0;
  double duration_s = 0, path_length_m = 0, min_speed_mps = 0, max_speed_mps = 0;
  int scene_boxes = 0;
  double valid_depth_fraction = 0;       ///< mean over frames of the share of pixels with depth
  double seconds_render = 0;             ///< ray casting, shading, noise
  double seconds_write = 0;              ///< waiting for PNG encoding (it overlaps the next frame's rendering)
  double seconds_total = 0;
};

/// Generates the data set into out_dir (created; existing files of the same names are replaced).
/// progress(done, total) is called after each frame. Throws std::invalid_argument for invalid options or
/// waypoints, vinav::InputError when a file cannot be written.
SimWorldResult write_sim_world(const std::filesystem::path& out_dir, const std::vector<Eigen::Vector2d>& waypoints,
                               const SimWorldOptions& options,
                               const std::function<void(int, int)>& progress = nullptr);

}  // namespace vinav::sim
