// The estimators of the paper experiment on one data set: VO alone and the (AF)EKF fusions, judged at the control
// points and by ATE/RPE.
#include "vinav/eval/report/experiment_runs.h"

#include <fmt/format.h>

#include <cmath>

#include "vinav/estimation/coupling.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/fusion_run.h"
#include "vinav/sensors/interpolation.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

std::vector<EstimatorSpec> experiment_estimators() {
  return {{"kinect", "Kinect only (VO)", false, "off", "absolute"},
          {"ekf_absolute", "IMU/Kinect EKF, absolute", true, "off", "absolute"},
          {"afekf_absolute", "IMU/Kinect AFEKF, absolute", true, "single", "absolute"},
          {"ekf_relative", "IMU/Kinect EKF, relative", true, "off", "relative"},
          {"afekf_relative", "IMU/Kinect AFEKF, relative", true, "single", "relative"}};
}

std::string default_coupling_name() {
  return to_string(resolve_coupling_mode(CouplingOptions{}.mode, true, false));  // the experiments fuse VO
}

namespace {

// The last camera frame of a 1 Hz run may precede the end of the true run by up to a period.
constexpr Timestamp kControlHoldNs = 1'000'000'000;

double yaw_of(const Quat& q) {
  const Mat3 R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

double seconds(Timestamp t, Timestamp t0) { return static_cast<double>(t - t0) * 1e-9; }

// Every k-th pose so that the series has about hz samples per second (the last pose always kept).
std::vector<size_t> subsample(const std::vector<StampedPose>& poses, double hz) {
  std::vector<size_t> idx;
  Timestamp next = poses.empty() ? 0 : poses.front().t;
  const Timestamp step = static_cast<Timestamp>(1e9 / hz);
  for (size_t i = 0; i < poses.size(); ++i)
    if (poses[i].t >= next || i + 1 == poses.size()) {
      idx.push_back(i);
      next = poses[i].t + step;
    }
  return idx;
}

nlohmann::json control_json(const ControlPointTable& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ControlPointRow& r : t.rows)
    rows.push_back({{"waypoint", r.pass.waypoint},
                    {"true", {r.pass.truth.x(), r.pass.truth.y()}},
                    {"has_estimate", r.has_estimate},
                    {"estimate", {r.estimate.x(), r.estimate.y()}},
                    {"miss_m", r.pass.miss_m}});
  return rows;
}

// ATE (SE(3)) and RPE (1 s) of camera poses against the camera truth, into j.
void trajectory_metrics(const std::vector<StampedPose>& truth_camera, const std::vector<StampedPose>& est_camera,
                        nlohmann::json& j) {
  j["poses"] = est_camera.size();
  if (truth_camera.empty()) return;
  try {
    const AteResult ate = compute_ate(truth_camera, est_camera, AlignMode::SE3);
    j["ate_m"] = ate.trans.rmse;
    j["ate_pairs"] = ate.pairs();
  } catch (const std::exception& e) {
    j["ate_note"] = e.what();
  }
  try {
    const RpeResult rpe = compute_rpe(truth_camera, est_camera, 1.0, DeltaUnit::Seconds);
    j["rpe_m"] = rpe.trans.rmse;
    j["rpe_deg"] = rpe.rot_deg.rmse;
  } catch (const std::exception& e) {
    j["rpe_note"] = e.what();
  }
}

}  // namespace

std::vector<StampedPose> anchor_at_start(const std::vector<StampedPose>& estimate,
                                         const std::vector<StampedPose>& truth, StartAnchor mode) {
  if (estimate.empty()) return estimate;
  const auto t0 = interpolate_pose(truth, estimate.front().t);
  if (!t0) return estimate;
  const Pose T_true = to_pose(*t0), T_est = to_pose(estimate.front());
  Pose A;  // truth world <- estimate world
  if (mode == StartAnchor::Se3) {
    A = T_true * T_est.inverse();
  } else {
    const Quat Rz(Eigen::AngleAxisd(yaw_of(T_true.q) - yaw_of(T_est.q), Vec3::UnitZ()));
    A = Pose(Rz, T_true.p - Rz * T_est.p);
  }
  std::vector<StampedPose> out;
  out.reserve(estimate.size());
  for (const StampedPose& p : estimate) out.push_back(to_stamped(p.t, A * to_pose(p)));
  return out;
}

nlohmann::json planar_series(const std::vector<StampedPose>& poses, double hz, Timestamp t0) {
  nlohmann::json t = nlohmann::json::array(), x = nlohmann::json::array(), y = nlohmann::json::array();
  for (size_t i : subsample(poses, hz)) {
    t.push_back(std::round(seconds(poses[i].t, t0) * 1000) / 1000);
    x.push_back(std::round(poses[i].p.x() * 1e4) / 1e4);
    y.push_back(std::round(poses[i].p.y() * 1e4) / 1e4);
  }
  return {{"t", t}, {"x", x}, {"y", y}};
}

nlohmann::json vo_run_json(const VoRunResult& run) {
  int keyframes = 0;
  for (const auto& f : run.frames) keyframes += f.stats.keyframe ? 1 : 0;
  return {{"frames", run.frames.size()},
          {"failed", run.failed()},
          {"failure_reasons", run.failure_reasons()},
          {"keyframes", keyframes},
          {"wall_s", run.wall_s},
          {"extractor", run.extractor_name}};
}

nlohmann::json run_estimator(const EstimatorSpec& spec, const EstimatorInputs& in, const std::filesystem::path& dir) {
  nlohmann::json j = {{"label", spec.label}, {"ok", false}};
  try {
    if (!in.vo) throw std::invalid_argument("no visual odometry run");
    std::vector<StampedPose> body, camera;
    const Pose T_c_b = in.calibration.T_b_c.inverse();
    if (!spec.fused) {
      // Every frame: a failed one keeps the last good pose (what the robot would have), so failures count.
      for (const PoseMeasurement& m : in.vo->absolute_measurements())
        camera.push_back(StampedPose{m.t_cur, m.q, m.p});
      for (const StampedPose& c : camera) body.push_back(to_stamped(c.t, to_pose(c) * T_c_b));
      body = anchor_at_start(body, in.truth_body, StartAnchor::Se3);
    } else {
      RunConfig rc = default_run_config();
      rc.imu = in.imu_csv;
      rc.pipeline.imu = in.imu;
      rc.pipeline.calibration = in.calibration;
      rc.has_calibration = true;
      FusionOptions& fo = rc.pipeline.fusion;
      if (!parse_fading_mode(spec.fading, &fo.filter.fading.mode))
        throw std::invalid_argument("unknown fading '" + spec.fading + "'");
      if (!parse_coupling_mode(spec.coupling, &fo.coupling.mode))
        throw std::invalid_argument("unknown coupling '" + spec.coupling + "'");
      sync_run_config(rc);
      const std::vector<PoseMeasurement> meas = fo.coupling.mode == CouplingOptions::Mode::Relative
                                                    ? in.vo->relative_measurements()
                                                    : in.vo->absolute_measurements();
      const FusionRunSummary s = run_fusion(rc, dir, &meas);
      body = anchor_at_start(read_tum_trajectory(dir / "fused.tum").poses, in.truth_body, StartAnchor::PositionYaw);
      camera = read_tum_trajectory(dir / "fused_frames.tum").poses;
      j["nis_mean"] = s.nis_mean;
      j["lambda_mean"] = s.lambda_mean;
      j["rejected"] = s.rejected;
      j["coasting"] = s.coasting;
      j["huber_weighted"] = s.huber_weighted;
      j["reanchors"] = s.reanchors;
      nlohmann::json lt = nlohmann::json::array(), lv = nlohmann::json::array();
      for (const EpochReport& r : s.epoch_reports) {
        lt.push_back(std::round(seconds(r.t, in.t0) * 1000) / 1000);
        lv.push_back(r.lambdas[0]);
      }
      j["lambda"] = {{"t", lt}, {"v", lv}};
    }
    if (body.empty()) throw std::runtime_error("no estimated poses");
    trajectory_metrics(in.truth_camera, camera, j);
    if (!in.passes.empty()) {
      const ControlPointTable t = evaluate_control_points(in.passes, body, kControlHoldNs);
      j["control"] = control_json(t);
      j["mean_abs"] = {t.mean_abs_error.x(), t.mean_abs_error.y()};
      j["mean_dist_m"] = t.mean_distance_m;
      j["missing"] = t.missing;
    }
    // The anchored planar trajectory and its error against the truth, for figures.
    nlohmann::json series = planar_series(body, in.series_hz, in.t0), err = nlohmann::json::array();
    for (size_t i : subsample(body, in.series_hz)) {
      Eigen::Vector2d truth;
      err.push_back(planar_position_at(in.truth_body, body[i].t, &truth)
                        ? nlohmann::json(std::round((body[i].p.head<2>() - truth).norm() * 1e4) / 1e4)
                        : nlohmann::json(nullptr));
    }
    series["err"] = err;
    j["series"] = series;
    j["ok"] = true;
  } catch (const std::exception& e) {
    j["ok"] = false;
    j["error"] = e.what();
  }
  return j;
}

nlohmann::json run_estimators(const EstimatorInputs& in, const std::filesystem::path& out_dir,
                              const std::function<void(const std::string&)>& status) {
  nlohmann::json all = nlohmann::json::object();
  for (const EstimatorSpec& spec : experiment_estimators()) {
    if (status) status(spec.name);
    all[spec.name] = run_estimator(spec, in, out_dir / spec.name);
  }
  return all;
}

}  // namespace vinav
