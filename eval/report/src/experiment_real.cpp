// The experiment's jobs on real fr1_xyz frames: the feature study of Tables 1-2 and the fusion with a semi-real IMU;
// and the 2-D SLAM study of Tables 3-4.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "vinav/eval/report/experiment_paper.h"
#include "vinav/eval/report/experiment_runs.h"
#include "vinav/eval/report/match_pair.h"
#include "vinav/eval/report/slam_report.h"
#include "vinav/eval/run/run_folder.h"
#include "vinav/sensors/tum_trajectory.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/camera.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {

namespace {

TumDataset load_fr1(const JobContext& ctx) {
  const auto root = ctx.data_dir / "tum_fr1_xyz";
  if (!std::filesystem::is_directory(root))
    throw InputError(root, 0, "the real TUM fr1_xyz folder is missing (give the data folder with --data)");
  return load_tum_dataset(root);
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

nlohmann::json run_features_job(const ExperimentJob&, const JobContext& ctx) {
  const TumDataset ds = load_fr1(ctx);
  const int n = static_cast<int>(ds.frames.size());
  const int pairs = std::min(ctx.settings.feature_pairs, std::max(0, n - 5));
  if (pairs < 1) throw std::invalid_argument("fr1_xyz has too few frames for a k -> k+5 pair");
  const CameraModel cam = tum_fr1_camera("tum_fr1 (built in)");
  // Classic SIFT (the paper's baseline), the paper's improved SIFT, vinav's default.
  const std::vector<std::string> methods = {"sift", "paper", "default"};
  nlohmann::json per_method = nlohmann::json::object();
  for (const auto& m : methods) per_method[m] = nlohmann::json::array();
  nlohmann::json frames = nlohmann::json::array();
  for (int p = 0; p < pairs; ++p) {
    const int k = pairs == 1 ? 0 : p * (n - 6) / (pairs - 1);
    const RgbdFrame& f1 = ds.frames[k];
    const RgbdFrame& f2 = ds.frames[k + 5];
    const cv::Mat im1 = load_rgb(f1), im2 = load_rgb(f2), d1 = load_depth(f1), d2 = load_depth(f2);
    frames.push_back({{"k", k}, {"rgb1", f1.rgb_path.filename().string()}, {"rgb2", f2.rgb_path.filename().string()}});
    for (const auto& m : methods) {
      if (ctx.status) ctx.status(fmt::format("pair {}/{} {}", p + 1, pairs, m));
      MatchPairOptions mo;
      mo.method = m;
      const MatchPairResult r = match_image_pair(mo, im1, im2, d1, d2, cam);
      per_method[m].push_back({{"name", r.name},
                               {"points1", r.a.keypoints.size()},
                               {"points2", r.b.keypoints.size()},
                               {"matches", r.matches.size()},
                               {"with_depth", r.with_depth},
                               {"inliers", r.ransac.measurement.inliers},
                               {"ms_detect", r.a.ms_detect + r.b.ms_detect},
                               {"ms_describe", r.a.ms_describe + r.b.ms_describe},
                               {"ms_match", r.ms_match},
                               {"ms_ransac", r.ms_ransac},
                               {"ms_total", r.ms_total()}});
    }
  }
  return {{"kind", "features"}, {"pairs", frames}, {"methods", per_method}, {"step", 5}};
}

nlohmann::json run_fr1_job(const ExperimentJob&, const JobContext& ctx) {
  namespace fs = std::filesystem;
  const TumDataset ds = load_fr1(ctx);
  if (!ds.groundtruth) throw InputError(ds.root / "groundtruth.txt", 0, "fr1_xyz needs its groundtruth");
  // VO on the first frames.
  RunConfig ro = default_run_config("default");
  ro.dataset = ds.root;
  ro.pipeline.camera = tum_fr1_camera("tum_fr1 (built in)");
  ro.has_camera = true;
  ro.max_frames = ctx.settings.fr1_frames;
  ro.pipelined = ctx.threads > 1;
  const VoRunResult vo = run_visual_odometry(ro, [&](const VoFrameResult&, int i, int n) {
    if (ctx.status) ctx.status(fmt::format("VO {}/{}", i + 1, n));
  });
  write_tum_trajectory(ctx.dir / "vo.tum", vo.trajectory(), "camera", "vinav visual odometry on fr1_xyz, method default");
  if (vo.frames.size() < 2) throw std::runtime_error("fr1_xyz: fewer than two frames processed");
  const Timestamp t_first = vo.frames.front().t, t_last = vo.frames.back().t;

  // The semi-real IMU (`vinav simulate imu`): a spline through the mocap poses of the colour camera, the IMU body
  // B = C, Xsens MTi noise at 100 Hz; only over the frames used (+0.5 s), so the filter does not coast past them.
  const sim::PoseSpline spline(ds.groundtruth->poses, sim::PoseSplineOptions{});
  const ImuNoiseParams noise = sim::xsens_mti_noise();
  EstimatorInputs in;
  in.vo = &vo;
  in.imu = noise;
  in.truth_camera = ds.groundtruth->poses;
  in.truth_body = ds.groundtruth->poses;
  in.t0 = t_first;
  nlohmann::json runs = nlohmann::json::array();
  for (int seed = 1; seed <= ctx.settings.fr1_imu_seeds; ++seed) {
    sim::ImuSynthOptions io;
    io.rate_hz = 100.0;
    io.t0 = spline.t0();
    io.seed = static_cast<std::uint64_t>(seed);
    std::vector<ImuSample> imu = sim::synthesize_imu(spline, noise, io);
    imu.erase(std::remove_if(imu.begin(), imu.end(),
                             [&](const ImuSample& s) { return s.t < t_first - 500'000'000 || s.t > t_last + 500'000'000; }),
              imu.end());
    in.imu_csv = ctx.dir / fmt::format("imu_s{}.csv", seed);
    write_imu_csv(in.imu_csv, imu);
    const fs::path dir = ctx.dir / fmt::format("imu_s{}", seed);
    runs.push_back({{"imu_seed", seed},
                    {"imu_samples", imu.size()},
                    {"estimators", run_estimators(in, dir, [&](const std::string& e) {
                       if (ctx.status) ctx.status(fmt::format("IMU seed {} {}", seed, e));
                     })}});
  }
  return {{"kind", "fr1"},
          {"vo", vo_run_json(vo)},
          {"spline_rms_position_m", spline.rms_position_residual()},
          {"truth", planar_series(ds.groundtruth->poses, 10.0, t_first)},
          {"runs", runs}};
}

nlohmann::json run_slam_job(const ExperimentJob& job, const JobContext& ctx) {
  SlamStudyData data = load_slam_study_data(ctx.data_dir / "bailey_slam", ctx.data_dir / "paper_tables");
  // As the README's headline study: known association; the AFEKF fades the vehicle block alone.
  data.filter.known_association = true;
  data.filter.fading.mode = job.scenario == "afekf" ? FadingOptions::Mode::Single : FadingOptions::Mode::Off;
  if (!slam2d::parse_fade_blocks("vehicle-block", &data.filter.fade_blocks))
    throw std::logic_error("fade blocks 'vehicle-block' unknown");
  slam2d::MonteCarloOptions mc;
  mc.runs = ctx.settings.slam_runs;
  mc.seed = 1;
  mc.trace_run = 0;
  mc.parallel = ctx.threads > 1;
  for (const PaperControlPoint& p : data.paper) mc.control_points.push_back(p.truth);
  std::string why;
  if (!mc.IsValid(&why)) throw std::invalid_argument("Monte-Carlo options: " + why);
  const slam2d::MonteCarloResult r =
      slam2d::run_monte_carlo(data.world, data.sim, data.filter, mc, [&](int d, int n) {
        if (ctx.status) ctx.status(fmt::format("run {}/{}", d, n));
      });
  SlamReportInfo info;
  info.filter_name = job.scenario;
  info.fade_blocks = "vehicle-block";
  info.threads = ctx.threads;
  write_slam_outputs(ctx.dir, data, mc, r, info);
  nlohmann::json cps = nlohmann::json::array();
  std::vector<double> ax, ay;
  for (const slam2d::ControlPointResult& cp : r.control_points) {
    if (cp.pass != 0) continue;
    const Eigen::Vector2d est = cp.truth.head<2>() + cp.mean_error;
    cps.push_back({{"point", cp.point + 1},
                   {"true", {cp.position.x(), cp.position.y()}},
                   {"estimate", {est.x(), est.y()}},
                   {"mean_abs", {cp.mean_abs_error.x(), cp.mean_abs_error.y()}},
                   {"distance_m", cp.distance}});
    ax.push_back(cp.mean_abs_error.x());
    ay.push_back(cp.mean_abs_error.y());
  }
  return {{"kind", "slam"},
          {"filter", job.scenario},
          {"runs", r.runs},
          {"failed_runs", r.failed_runs},
          {"control", cps},
          {"mean_abs", {mean_of(ax), mean_of(ay)}},
          {"time_rmse_pos_m", r.time_rmse_pos},
          {"mean_nees", r.overall.mean_nees},
          {"nees_bounds", {r.nees_lower, r.nees_upper}},
          {"wall_s", r.wall_s}};
}

}  // namespace vinav
