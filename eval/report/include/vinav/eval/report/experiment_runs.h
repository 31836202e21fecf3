// The estimators of the paper experiment on one data set: Kinect-only visual odometry and the IMU/Kinect filters
// (EKF and the paper's AFEKF, absolute coupling as the paper, relative coupling), each judged at the control points
// and by ATE/RPE, as the JSON a job returns. Calls the pipelines of eval/run as a library.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vinav/eval/report/control_points.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// One estimator of the study.
struct EstimatorSpec {
  std::string name;    ///< file-name safe: "kinect", "ekf_absolute", "afekf_absolute", "ekf_relative", ...
  std::string label;   ///< for tables: "Kinect only (VO)", "IMU/Kinect EKF, absolute", ...
  bool fused = false;  ///< false: the VO alone
  std::string fading = "off";         ///< off | single
  std::string coupling = "absolute";  ///< absolute | relative
};

/// Kinect only, then EKF and AFEKF with absolute coupling (the paper's), then both with relative coupling.
std::vector<EstimatorSpec> experiment_estimators();
/// The coupling vinav uses for visual odometry when none is configured (auto resolved), for the report.
std::string default_coupling_name();

/// How an estimate is put into the truth's world before the control points: the paper starts every run at the
/// known start pose. The VO by its first pose (SE(3)); a filter, whose world is gravity-levelled, by position and yaw.
enum class StartAnchor { Se3, PositionYaw };
/// The estimate moved so that its first pose coincides with the truth at that stamp (SE3) or shares its position
/// and yaw (PositionYaw). Returns the input when the truth does not cover the first stamp.
std::vector<StampedPose> anchor_at_start(const std::vector<StampedPose>& estimate,
                                         const std::vector<StampedPose>& truth, StartAnchor mode);

/// What the estimators are run on.
struct EstimatorInputs {
  const VoRunResult* vo = nullptr;                 ///< the visual odometry run (camera poses T_w_c)
  std::filesystem::path imu_csv;                   ///< the IMU log (EuRoC CSV) for the fused estimators
  ImuNoiseParams imu;                              ///< its noise model, used by the filter as is
  CameraImuCalibration calibration;                ///< T_b_c and td
  std::vector<StampedPose> truth_body;             ///< T_w_b (control points; may be empty: no control points)
  std::vector<StampedPose> truth_camera;           ///< T_w_c (ATE/RPE)
  std::vector<ControlPointPass> passes;            ///< control points of truth_body (may be empty)
  double series_hz = 10.0;                         ///< rate of the trajectory/error series kept for figures
  Timestamp t0 = 0;                                ///< stamps of the series are seconds from t0
};

/// Runs one estimator into out_dir (fusion run folder) and returns its JSON: ok, error, control (rows), mean_abs,
/// mean_dist_m, missing, ate_m, rpe_m, rpe_deg, poses, nis_mean, lambda_mean, rejected, coasting, reanchors,
/// series {t, x, y, err} and lambda {t, v}. An estimator that throws returns {"ok": false, "error": ...}.
nlohmann::json run_estimator(const EstimatorSpec& spec, const EstimatorInputs& in, const std::filesystem::path& out_dir);

/// Every estimator of experiment_estimators(), keyed by name.
nlohmann::json run_estimators(const EstimatorInputs& in, const std::filesystem::path& out_dir,
                              const std::function<void(const std::string&)>& status = {});

/// A planar series {t, x, y} of a trajectory at about hz (t in seconds from t0).
nlohmann::json planar_series(const std::vector<StampedPose>& poses, double hz, Timestamp t0);

/// The front-end summary of a VO run: frames, failed, failure reasons, keyframes, wall time.
nlohmann::json vo_run_json(const VoRunResult& run);

}  // namespace vinav
