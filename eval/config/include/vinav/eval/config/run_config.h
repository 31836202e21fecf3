// The one configuration of a run (`vinav run`, library callers): built once by load_run_config, then only read.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vinav/eval/config/config.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// The named pipelines of `vinav run --method` (and of tests/accuracy/vo_accuracy.cpp):
///   default   — vinav's default descriptor, frame-to-keyframe + reprojection refinement over the 5 keyframes
///               nearest in pose (DESIGN.md "What a sparse RGB-D VO needs");
///   paper     — the paper's pipeline: its improved SIFT preset, frame-to-frame RANSAC with the paper's
///               angle-parametrised similarity adjustment (Φ, Ω, K, λ, ΔX) as the refit;
///   sift, orb — cv::SIFT / cv::ORB in the default (keyframe) pipeline;
///   sift-f2f  — the classic frame-to-frame cv::SIFT + RANSAC/Umeyama pipeline;
///   radial    — the radial ring descriptor in the default pipeline.
std::vector<std::string> vo_method_names();
/// Sets features and vo for the named method (features.method and the VO's mode/refit); false if unknown.
bool apply_vo_method(const std::string& name, FeatureOptions* features, VoOptions* vo);

/// A closed interval of seconds since the first frame of the data set (`--drop-frames T0:T1`).
struct TimeWindow {
  double t0_s = 0.0, t1_s = 0.0;
  bool contains(double t_s) const { return t_s >= t0_s && t_s <= t1_s; }
};

/// How the filter's initial state is found (`--init`). Auto: fixes start from the first fix; visual odometry from a
/// static window when the IMU log begins with one, else (a body moving at the start) with the relative coupling by the
/// batch start (estimation/graph/batch_start.h), falling back to the levelled guess when the first seconds have too
/// few motions; with the absolute coupling from the levelled guess.
/// Level: the IMU's own start (static window, or levelled from the mean specific force), never the batch start.
/// Batch: the batch start or an error.
enum class FusionInit { Auto, Static, FirstFix, Level, Batch };
const char* to_string(FusionInit init);
bool parse_fusion_init(const std::string& text, FusionInit* init);

/// The Ceres graph smoothers run beside the filter (`vinav run --smoother`, eval/run/graph_run.h).
struct GraphRunOptions {
  std::string smoother;  ///< "window", "batch" or "both"; empty = none
  int window_size = 10;  ///< N keyframes of the window
  bool estimate_td = false;  ///< estimate the camera-IMU offset td from the configured one (`--estimate-td`)
  double td_sigma_s = 0.02;  ///< its prior σ (`--td-sigma`)
  /// Huber threshold of the graph's pose factors, √χ²(6, p) σ (`--graph-huber P`; 0: no robust loss); negative:
  /// the filter's robust model (graph_options_for: none when filter.robust.mode is off, else its huber_probability).
  double huber_probability = -1.0;
  bool IsValid(std::string* error) const;
  bool window() const { return smoother == "window" || smoother == "both"; }
  bool batch() const { return smoother == "batch" || smoother == "both"; }
};

/// A file the configuration came from, with who named it; path empty for the defaults in code.
struct ConfigSource {
  std::string role;             ///< "config", "config_include", "camera", "imu_noise", "calibration"
  std::filesystem::path path;
  std::string origin;           ///< "--config", "--camera", "data set", "default", "identity", ...
};

/// Everything one run needs that is not data: what to read, the sensors, every module's options, how to run.
struct RunConfig {
  // What the run reads (empty = not used).
  std::filesystem::path dataset;     ///< TUM RGB-D folder: the visual odometry runs over it
  std::filesystem::path imu;         ///< IMU CSV: fuse (the VO, or the fixes)
  std::filesystem::path poses;       ///< TUM file of body fixes T_w_b, fused instead of the VO
  std::filesystem::path init_state;  ///< state CSV (t,p,q_wxyz,v,bg,ba) for the initial v and biases

  /// Camera, IMU noise, calibration, features, vo, fusion (filter, coupling), alignment. pipeline.fusion.filter.imu
  /// is pipeline.imu and pipeline.fusion.coupling.{T_b_c, td_s} is pipeline.calibration (load_run_config keeps
  /// them equal; sync_run_config does it after a change in code).
  PipelineConfig pipeline;
  std::string method = "default";    ///< the vo_method_names() preset the features/vo sections started from
  bool has_camera = false;           ///< a camera file was named (else CameraModel's defaults)
  bool has_calibration = false;      ///< a calibration was named (a file, or "identity" asked for)

  // How the run goes.
  int max_frames = 0;                ///< 0 = every associated frame
  bool skip_bad = false;             ///< skip and count bad records and images (every reader) instead of failing
  bool pipelined = true;             ///< decode frame i + 2 and extract frame i + 1 on two workers while i is tracked
  std::vector<TimeWindow> drop_frames;  ///< frames inside are not given to the VO (a visual outage)
  double pose_sigma_m = 0.01;        ///< σ per axis of a --poses fix position (m)
  double pose_sigma_deg = 0.5;       ///< σ per axis of a --poses fix rotation (deg)
  FusionInit init = FusionInit::Auto;
  double init_span_s = 3.0;          ///< the batch start's span: measurements within it of the start (`--init-span`)
  GraphRunOptions graph;             ///< smoothers beside the filter (none by default)

  std::vector<ConfigSource> sources;  ///< where camera, IMU noise, calibration and options came from, in order

  /// Whole-run checks (every module's IsValid, paths that belong together); the reason in *error.
  bool IsValid(std::string* error) const;
  /// Whether the fusion coasts on visual measurements (dataset and imu) rather than fixes.
  bool fuses_vo() const { return !imu.empty() && !dataset.empty(); }
};

/// The files a run's configuration comes from, besides the defaults in code (the command line names them).
struct RunConfigFiles {
  std::filesystem::path dataset;     ///< --dataset: becomes RunConfig::dataset; its own files are read (step 3)
  std::filesystem::path pipeline;    ///< --config: a pipeline file (config/pipelines/default.yaml lists every key)
  std::filesystem::path camera;      ///< --camera: beats the pipeline file's camera and the data set's camera.yaml
  std::filesystem::path imu_noise;   ///< --imu-config: beats the pipeline file's imu and the data set's imu.yaml
  std::string calibration;           ///< --calibration FILE | "identity": beats the file's and calibration.yaml
  std::string method;                ///< --method: applied after the pipeline file's keys
  /// A live IMU stream will be fused with the visual odometry (`vinav live --imu`): no IMU file is named, yet the
  /// calibration rule holds as for RunConfig::fuses_vo().
  bool live_imu = false;
};

/// Builds a run's configuration once, in this order:
///   1. the defaults in code (every options struct's own, the `method` preset);
///   2. the pipeline file (files.pipeline), its `method:` preset before its keys;
///   3. the data set's own files, DIR/camera.yaml, DIR/imu.yaml, DIR/calibration.yaml, each only for a section
///      the pipeline file did not set;
///   4. the files named on the command line (files.camera, files.imu_noise, files.calibration), then files.method;
///   5. apply_flags(config): the command line's values;
/// then keeps imu and calibration equal in the filter and coupling, and validates. Fusing the visual odometry
/// with an IMU (fuses_vo(), or files.live_imu) and no calibration anywhere is a std::invalid_argument naming the key
/// 'calibration' and where it was looked for (ask for "identity").
/// Throws InputError (file, line, key) for bad files, std::invalid_argument for bad values.
RunConfig load_run_config(const RunConfigFiles& files, const std::function<void(RunConfig&)>& apply_flags = {});

/// The defaults of a method without any file (tests, benchmarks, library callers).
RunConfig default_run_config(const std::string& method = "default");

/// Copies pipeline.imu into the filter and pipeline.calibration into the coupling (after a change in code).
void sync_run_config(RunConfig& config);

/// Parses "T0:T1" (seconds, T0 <= T1, both finite and >= 0); std::invalid_argument naming the text otherwise.
TimeWindow parse_time_window(const std::string& text);

}  // namespace vinav
