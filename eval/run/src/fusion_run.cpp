// `vinav run` fusion part: reads the IMU log and fixes (or takes VO measurements), runs the AFEKF, writes the run
// folder's fused.tum, fused_frames.tum, filter.csv (appended as they come) and the summary.json["fusion"] object.
#include "vinav/eval/run/fusion_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vinav/eval/config/config.h"
#include "vinav/estimation/graph/batch_start.h"
#include "vinav/eval/run/graph_run.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/state_csv.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

namespace {

std::vector<PoseMeasurement> fixes_from_file(const std::filesystem::path& path, double sigma_m, double sigma_deg,
                                             bool skip_bad, SkipReport* skipped) {
  TumReadOptions ro;
  ro.policy.skip_bad = skip_bad;
  const TumTrajectory tum = read_tum_trajectory(path, ro);
  *skipped = tum.skipped;
  if (tum.poses.empty()) throw InputError(path, 0, "no poses");
  return pose_fixes(tum.poses, sigma_m, sigma_deg * M_PI / 180.0);
}

std::string filter_csv_header() {
  std::string h = "t,nis,dof,gated,lambda";
  for (const char* b : {"p", "v", "att", "bg", "ba"})
    for (const char* a : {"x", "y", "z"}) h += std::string(",sigma_") + b + "_" + a;
  return h + ",outcome,weight,nis0,lambda_vel,lambda_bias\n";
}

std::string filter_csv_row(const EpochReport& r) {
  std::string row = format_ns_as_seconds(r.t) +
                    fmt::format(",{:.6g},{},{},{:.6g}", r.nis, r.dof, r.gated() ? 1 : 0, r.lambdas[0]);
  for (int i = 0; i < 15; ++i) row += fmt::format(",{:.6g}", r.sigmas[i]);
  return row + "," + to_string(r.outcome) +
         fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}\n", r.weight, r.nis0, r.lambdas[1], r.lambdas[2]);
}

}  // namespace

FusionRunSummary run_fusion(const RunConfig& cfg, const std::filesystem::path& out_dir,
                            const std::vector<PoseMeasurement>* vo, const RunNote& note,
                            const std::vector<PoseMeasurement>* vo_motions) {
  std::string error;
  if (cfg.imu.empty()) throw std::invalid_argument("fusion needs an IMU log (--imu)");
  if (!cfg.IsValid(&error)) throw std::invalid_argument(error);
  if (!vo && cfg.poses.empty()) throw std::invalid_argument("fusion needs --poses FIXES.tum or visual odometry");
  std::filesystem::create_directories(out_dir);
  auto say = [&](const std::string& s) {
    if (note) note(s);
  };
  const std::string imu_path = cfg.imu.string(), poses_path = cfg.poses.string();

  // Inputs.
  BadRecordPolicy policy;
  policy.skip_bad = cfg.skip_bad;
  const ImuLog log = read_imu_csv(cfg.imu, policy);
  if (log.samples.size() < 2) throw InputError(cfg.imu, 0, "fewer than two IMU samples");
  FusionOptions fo = cfg.pipeline.fusion;
  std::vector<PoseMeasurement> measurements;
  SkipReport fixes_skipped;
  const bool fixes = vo == nullptr;
  if (fixes) {
    measurements = fixes_from_file(cfg.poses, cfg.pose_sigma_m, cfg.pose_sigma_deg, cfg.skip_bad, &fixes_skipped);
    fo.coupling.world_is_filter_world = true;
    fo.coupling.T_b_c = Pose();
  } else {
    measurements = *vo;
    fo.coupling.world_is_filter_world = false;
  }
  const CouplingOptions::Mode configured_coupling = fo.coupling.mode;
  std::string coupling_why;
  fo.coupling.mode = resolve_coupling_mode(fo.coupling.mode, !fixes, fo.smooth, &coupling_why);
  std::stable_sort(measurements.begin(), measurements.end(),
                   [](const PoseMeasurement& a, const PoseMeasurement& b) { return a.t_cur < b.t_cur; });
  const Timestamp td_ns = static_cast<Timestamp>(std::llround(fo.coupling.td_s * 1e9));
  // Measurements outside the IMU log cannot be applied, and the first fix must not start the filter off the log.
  const Timestamp imu_t0 = log.samples.front().t, imu_t1 = log.samples.back().t;
  const size_t given = measurements.size();
  measurements.erase(std::remove_if(measurements.begin(), measurements.end(),
                                    [&](const PoseMeasurement& m) {
                                      const Timestamp t = m.t_cur + td_ns;
                                      return t < imu_t0 || t > imu_t1;
                                    }),
                     measurements.end());
  const size_t outside = given - measurements.size();
  const std::string source = fixes ? poses_path : std::string("the visual odometry");
  if (measurements.empty() && given > 0)
    throw InputError(fixes ? cfg.poses : cfg.imu, 0,
                     fmt::format("none of the {} measurements of {} lies inside the IMU log's span {} – {} s (td {} s)",
                                 given, source, format_ns_as_seconds(imu_t0), format_ns_as_seconds(imu_t1),
                                 fo.coupling.td_s));
  if (outside > 0)
    say(fmt::format("fusion: {} of {} measurements of {} lie outside the IMU log's span {} – {} s: not used", outside,
                    given, source, format_ns_as_seconds(imu_t0), format_ns_as_seconds(imu_t1)));

  // Initial state.
  const AlignmentResult align = static_coarse_alignment(log.samples, cfg.pipeline.alignment, fo.filter.imu.rate_hz);
  NavState x0;
  std::string init_used;
  double sigma_p = 0.01, sigma_v = 0.3, sigma_att = 2.0 * M_PI / 180.0;
  size_t first_meas = 0;
  if (cfg.init == FusionInit::Static && !align.ok) throw std::runtime_error("--init static: " + align.reason);
  if (cfg.init == FusionInit::Batch && fixes)
    throw std::runtime_error("--init batch: the batch start is for visual odometry (fixes start from the first fix)");
  if (fixes && cfg.init != FusionInit::Static && cfg.init != FusionInit::Level) {
    // The first fix gives the pose; velocity from the first two fixes; gyro bias from a static window if any.
    const PoseMeasurement& f0 = measurements.front();
    x0.t = f0.t_cur + td_ns;
    x0.q = f0.q;
    x0.p = f0.p;
    if (measurements.size() > 1)
      x0.v = (measurements[1].p - f0.p) / ((measurements[1].t_cur - f0.t_cur) * 1e-9);
    sigma_p = cfg.pose_sigma_m;
    sigma_att = cfg.pose_sigma_deg * M_PI / 180.0;
    if (align.ok) x0.bg = align.gyro_bias;
    first_meas = 1;
    init_used = "first-fix";
  } else {
    const ImuStart start = start_from_imu(
        log.samples, align,
        measurements.empty() ? std::nullopt : std::optional<Timestamp>(measurements.front().t_cur + td_ns));
    x0 = start.x0;
    sigma_v = start.sigma_v;
    sigma_att = start.sigma_att;
    if (fixes) x0.p = measurements.front().p;  // --init static with fixes: attitude and bias static, position fixed
    init_used = start.kind;
  }
  if (!cfg.init_state.empty()) {
    if (!take_velocity_and_biases(read_state_csv(cfg.init_state), 30'000'000, &x0))
      throw InputError(cfg.init_state, 0, "no state row within 30 ms of the start " + format_ns_as_seconds(x0.t));
    sigma_v = 0.02;
    init_used += "+init-state";
  }
  x0.t = std::clamp(x0.t, log.samples.front().t, log.samples.back().t - 1);
  Mat15 P0 = initial_covariance(sigma_p, sigma_v, sigma_att, fo.filter.imu);
  if (!fixes && coupling_uses_clones(fo.coupling.mode)) {
    fix_start_gauge(x0.q, &P0);
    init_used += ", start pose fixed (gauge)";
  }
  std::vector<PoseMeasurement> to_apply(measurements.begin() + static_cast<long>(first_meas), measurements.end());
  // A body moving at the start: the first seconds solved as a batch, the filter started from its last state and
  // marginal (estimation/graph/batch_start.h says why and when by default).
  BatchStart batch;
  size_t measurements_in_batch = 0;     // of the measurements given, solved by the batch start
  std::vector<Timestamp> batch_frames;  // camera stamps of the frames the batch start solved, before the filter's
  const bool moving_vo_start = !fixes && !align.ok && cfg.init_state.empty();
  if (cfg.init == FusionInit::Batch ||
      (cfg.init == FusionInit::Auto && batch_start_by_default(moving_vo_start, fo.coupling.mode))) {
    BatchStartOptions bo;
    bo.span_s = cfg.init_span_s;
    const bool from_motions = vo_motions && fo.coupling.mode == CouplingOptions::Mode::Absolute;
    batch = batch_start(log.samples, from_motions ? *vo_motions : to_apply, fo, x0, P0, bo);
    // The filter's first measurement: the one at the batch's last keyframe (its anchor, or its chain's start).
    size_t first = batch.first_measurement;
    if (batch.ok && from_motions) {
      first = to_apply.size();
      for (size_t i = 0; i < to_apply.size() && first == to_apply.size(); ++i)
        if (std::llabs(to_apply[i].t_cur + td_ns - batch.x0.t) <= 1'000'000) first = i;
      if (first == to_apply.size()) {
        batch.ok = false;
        batch.message = "batch start: no pose at the window's last motion";
      }
    }
    if (batch.ok) {
      for (size_t i = 0; i < first; ++i)
        if (to_apply[i].ok() && (batch_frames.empty() || batch_frames.back() != to_apply[i].t_cur))
          batch_frames.push_back(to_apply[i].t_cur);
      x0 = batch.x0;
      P0 = batch.P0;
      to_apply.erase(to_apply.begin(), to_apply.begin() + static_cast<long>(first));
      measurements_in_batch = first;
      init_used += ", then " + batch.message;
    } else if (cfg.init == FusionInit::Batch) {
      throw std::runtime_error("--init batch: " + batch.message);
    } else {
      init_used += " (" + batch.message + ": the filter starts from the levelled guess)";
    }
  }
  say(fmt::format("fusion: {} IMU samples, {} {} , init {}, fading {}, coupling {} ({})", log.samples.size(),
                  to_apply.size(), fixes ? "fixes" : "visual measurements", init_used,
                  to_string(fo.filter.fading.mode), to_string(fo.coupling.mode), coupling_why));

  // Outputs, appended and flushed as they come: a run that stops keeps what it had.
  TumTrajectoryWriter fused(out_dir / "fused.tum", "body (IMU) B in world W",
                            "vinav fused trajectory, IMU rate, forward filter");
  TumTrajectoryWriter fused_frames(out_dir / "fused_frames.tum",
                                   fixes ? "body (IMU) B in world W (fix stamps)" : "camera C in world W",
                                   "vinav fused pose at each measurement stamp (camera clock), after its update");
  std::ofstream filter_csv(out_dir / "filter.csv", std::ios::trunc);
  if (!filter_csv) throw InputError(out_dir / "filter.csv", 0, "cannot create the file");
  filter_csv << filter_csv_header() << std::flush;
  FusionRunSummary sum;
  int batch_frames_written = 0;
  if (batch.ok) {
    // The batch's states before the filter's start: its body trajectory and the frames inside the span.
    if (fo.record_imu_rate)
      for (const StampedPose& p : batch.body)
        if (p.t < x0.t) fused.append(p);
    // A frame whose stamp the batch has a keyframe at (within 1 ms: the start sits 1 ns before the first frame).
    for (const Timestamp t_cam : batch_frames)
      for (const NavState& k : batch.keyframes)
        if (std::llabs(k.t - (t_cam + td_ns)) <= 1'000'000 && k.t < x0.t) {
          const Pose T_w_c = k.pose() * fo.coupling.T_b_c;
          sum.fused_frames.push_back(StampedPose{t_cam, T_w_c.q, T_w_c.p});
          fused_frames.append(sum.fused_frames.back());
          ++batch_frames_written;
          break;
        }
  }
  double nis_sum = 0, lambda_sum = 0;
  int nis_n = 0, linearisations_sum = 0;  // over the applied updates (nis_n of them)
  const Timestamp t_begin = x0.t, t_end = log.samples.back().t;
  FusionObserver observer;
  observer.progress = [&](Timestamp t) {
    if ((t - t_begin) % 10'000'000'000LL < 1'000'000'000)
      say(fmt::format("fusion: {:.0f} / {:.0f} s", (t - t_begin) * 1e-9, (t_end - t_begin) * 1e-9));
  };
  if (fo.record_imu_rate) observer.body_pose = [&](const StampedPose& p) { fused.append(p); };
  observer.epoch = [&](const EpochReport& r, const NavState& x, Timestamp t_cam) {
    const Pose T_w_c = x.pose() * fo.coupling.T_b_c;
    sum.fused_frames.push_back(StampedPose{t_cam, T_w_c.q, T_w_c.p});
    fused_frames.append(sum.fused_frames.back());
    filter_csv << filter_csv_row(r) << std::flush;
    if (!filter_csv) throw InputError(out_dir / "filter.csv", 0, "write failed");
    if (r.dof > 0 && r.outcome != EpochReport::Outcome::Rejected)
      nis_sum += r.nis, linearisations_sum += r.linearisations, ++nis_n;
    lambda_sum += r.lambdas.maxCoeff();  // the largest factor applied at the epoch
  };
  // The posterior covariance of every epoch (filter_covariance.csv, ~2.2 kB an epoch): the filter's NEES against the
  // truth and against the batch (vinav compare).
  fo.record_covariance = true;
  const FusionOutput out = run_loose_fusion(log.samples, to_apply, fo, x0, P0, observer);
  if (!out.epoch_covariances.empty()) {
    std::vector<StateWithCovariance> rows;
    for (size_t k = 0; k < out.epoch_covariances.size() && k < out.epoch_states.size(); ++k)
      rows.push_back({out.epoch_states[k], out.epoch_covariances[k]});
    write_state_covariance_csv(out_dir / "filter_covariance.csv", rows,
                               {"vinav forward filter: posterior state and covariance after each measurement epoch"});
  }
  if (fo.smooth)
    write_tum_trajectory(out_dir / "smoothed.tum", out.smoothed_body, "body (IMU) B in world W",
                         "vinav smoothed trajectory, IMU rate, RTS smoother over the forward filter (not causal)");
  // The graph smoothers see exactly what the filter saw: samples, measurements, x0, P0 and noise model; the batch
  // starts from the filter's epoch states. How the filter applied each measurement (epochs by camera stamp; one not
  // reached keeps weight 1): 0 rejected, its Huber weight, 1 as is.
  std::vector<double> weights(to_apply.size(), 1.0);
  for (size_t e = 0, i = 0; e < out.epochs.size(); ++e) {
    while (i < to_apply.size() && to_apply[i].t_cur < out.epoch_camera_t[e]) ++i;
    if (i == to_apply.size()) break;
    if (to_apply[i].t_cur != out.epoch_camera_t[e]) continue;
    const EpochReport& r = out.epochs[e];
    weights[i++] = r.outcome == EpochReport::Outcome::Rejected ? 0.0
                   : r.outcome == EpochReport::Outcome::HuberWeighted ? r.weight
                                                                       : 1.0;
  }
  const nlohmann::json graph = cfg.graph.smoother.empty()
                                   ? nlohmann::json()
                                   : run_graph_smoothers(cfg.graph, fo, log.samples, to_apply, x0, P0,
                                                         out.epoch_states, weights, out_dir, say);

  sum.plot_title =
      fmt::format("vinav fusion: {}, fading {}, coupling {}",
                  fixes ? cfg.poses.filename().string() : "visual odometry",
                  to_string(fo.filter.fading.mode), to_string(fo.coupling.mode));
  sum.epoch_reports = out.epochs;
  sum.imu_samples = out.counts.imu_samples;
  sum.epochs = out.counts.epochs;
  sum.applied = out.counts.applied;
  sum.huber_weighted = out.counts.huber_weighted;
  sum.rejected = out.counts.rejected;
  sum.coasting = out.counts.coasting;
  sum.zupts = out.counts.zupts;
  sum.ground_vehicle_updates = out.counts.ground_vehicle_updates;
  sum.reanchors = out.reanchors;
  sum.nis_mean = nis_n ? nis_sum / nis_n : 0.0;
  sum.lambda_mean = out.epochs.empty() ? 1.0 : lambda_sum / out.epochs.size();
  sum.seconds_cpu = out.cpu_seconds;
  const double span_s = (out.body.empty() ? 0.0 : (out.body.back().t - out.body.front().t) * 1e-9);
  nlohmann::json j = {
      {"imu", imu_path},
      {"imu_bytes", std::filesystem::file_size(cfg.imu)},
      {"measurements", fixes ? poses_path : std::string("visual odometry")},
      {"init", init_used},
      {"batch_start",
       batch.ok ? nlohmann::json{{"motions", batch.motions},
                                 {"measurements_used", measurements_in_batch},
                                 {"until_s", format_ns_as_seconds(x0.t)},
                                 {"iterations", batch.iterations},
                                 {"frames_written", batch_frames_written}}
                : nlohmann::json(nullptr)},
      {"fading", to_string(fo.filter.fading.mode)},
      {"max_iterations", fo.filter.max_iterations},
      {"linearisations_mean", nis_n ? static_cast<double>(linearisations_sum) / nis_n : 0.0},
      {"coupling", to_string(fo.coupling.mode)},
      {"coupling_configured", to_string(configured_coupling)},
      {"coupling_reason", coupling_why},
      {"robust", fo.filter.robust.mode != RobustOptions::Mode::Off},
      {"zupt", fo.zupt},
      {"ground_vehicle", fo.ground_vehicle},
      {"smoothed", fo.smooth},
      {"td_s", fo.coupling.td_s},
      {"gyro_noise_scale", fo.filter.gyro_noise_scale},
      {"accel_noise_scale", fo.filter.accel_noise_scale},
      {"counts",
       {{"imu_samples", sum.imu_samples}, {"epochs", sum.epochs}, {"applied", sum.applied},
        {"huber_weighted", sum.huber_weighted}, {"rejected", sum.rejected}, {"coasting", sum.coasting},
        {"zupts", sum.zupts}, {"ground_vehicle_updates", sum.ground_vehicle_updates}, {"reanchors", sum.reanchors}, {"skipped_measurements", out.counts.skipped_measurements},
        {"measurements_outside_imu", outside},
        {"imu_bad_records_skipped", log.skipped.skipped},
        {"fix_bad_records_skipped", fixes_skipped.skipped}}},
      {"nis_mean", sum.nis_mean},
      {"lambda_mean", sum.lambda_mean},
      {"filter_cpu_s", sum.seconds_cpu},
      {"real_time_factor", span_s > 0 ? sum.seconds_cpu / span_s : 0.0},
      {"initial_bias", {{"gyro_radps", {x0.bg.x(), x0.bg.y(), x0.bg.z()}},
                        {"accel_mps2", {x0.ba.x(), x0.ba.y(), x0.ba.z()}}}},
  };
  if (!log.skipped.first_reason.empty()) j["imu_first_bad_record"] = log.skipped.first_reason;
  if (!fixes_skipped.first_reason.empty()) j["fix_first_bad_record"] = fixes_skipped.first_reason;
  if (!out.epoch_states.empty()) {
    const NavState& xf = out.epoch_states.back();
    j["final_bias"] = {{"gyro_radps", {xf.bg.x(), xf.bg.y(), xf.bg.z()}},
                       {"accel_mps2", {xf.ba.x(), xf.ba.y(), xf.ba.z()}}};
  }
  if (!graph.is_null()) j["graph"] = graph;
  sum.json = j;
  say(fmt::format("fusion: {} epochs ({} applied, {} Huber-weighted, {} rejected, {} coasting), NIS mean {:.2f}, "
                  "filter {:.2f} s CPU",
                  sum.epochs, sum.applied, sum.huber_weighted, sum.rejected, sum.coasting, sum.nis_mean,
                  sum.seconds_cpu));
  return sum;
}

}  // namespace vinav
