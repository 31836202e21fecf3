// The simulated paper paths of the experiment (Tables 5-10): render a world, run the front ends and the estimators.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "vinav/eval/report/experiment_paper.h"
#include "vinav/eval/report/experiment_runs.h"
#include "vinav/eval/run/run_folder.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/sim/world_dataset.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {

std::vector<Eigen::Vector2d> paper_control_waypoints(const std::string& scenario) {
  std::vector<Eigen::Vector2d> w = sim::paper_waypoints(scenario);
  if (scenario == "ellipse") w.pop_back();  // Table 7 ends at waypoint 7; the loop's return is not a row
  return w;
}

nlohmann::json run_sim_job(const ExperimentJob& job, const JobContext& ctx) {
  namespace fs = std::filesystem;
  auto status = [&](const std::string& s) {
    if (ctx.status) ctx.status(s);
  };
  // The world: the paper's 1 Hz camera and 100 Hz IMU (Xsens MTi noise), a room around the path.
  sim::SimWorldOptions wo;
  wo.seed = static_cast<std::uint64_t>(job.seed);
  wo.path.closed = sim::paper_scenario_closed(job.scenario);
  wo.path.duration_s = ctx.settings.sim_duration_s;
  const fs::path world = ctx.dir / "world";
  const sim::SimWorldResult w = sim::write_sim_world(world, sim::paper_waypoints(job.scenario), wo, [&](int d, int n) {
    status(fmt::format("render {}/{}", d, n));
  });
  nlohmann::json result = {{"kind", "sim"},
                           {"scenario", job.scenario},
                           {"seed", job.seed},
                           {"world",
                            {{"frames", w.frames},
                             {"imu_samples", w.imu_samples},
                             {"duration_s", w.duration_s},
                             {"path_length_m", w.path_length_m},
                             {"speed_min_mps", w.min_speed_mps},
                             {"speed_max_mps", w.max_speed_mps},
                             {"render_s", w.seconds_total}}}};

  EstimatorInputs in;
  in.truth_body = read_tum_trajectory(world / "groundtruth_body.tum").poses;
  in.truth_camera = read_tum_trajectory(world / "groundtruth.txt").poses;
  in.passes = find_control_point_passes(in.truth_body, paper_control_waypoints(job.scenario));
  // A shortened path (sim_duration_s) ends before its last waypoints: from the first one not passed on, none counts.
  if (ctx.settings.sim_duration_s > 0)
    in.passes.erase(std::find_if(in.passes.begin(), in.passes.end(),
                                 [](const ControlPointPass& p) { return !p.within_radius; }),
                    in.passes.end());
  in.imu_csv = world / "imu.csv";
  in.imu = wo.imu;
  in.calibration.T_b_c = wo.T_b_c;
  in.calibration.td_s = wo.imu_synth.td_s;
  in.t0 = in.truth_body.front().t;
  result["truth"] = planar_series(in.truth_body, 10.0, in.t0);
  nlohmann::json passes = nlohmann::json::array();
  for (const ControlPointPass& p : in.passes)
    passes.push_back({{"waypoint", p.waypoint}, {"t", (p.t - in.t0) * 1e-9}, {"miss_m", p.miss_m}});
  result["passes"] = passes;

  for (const std::string& frontend : ctx.settings.frontends) {
    const fs::path dir = ctx.dir / frontend;
    fs::create_directories(dir);
    RunConfig ro = default_run_config(frontend);
    ro.dataset = world;
    ro.pipeline.camera = wo.camera;
    ro.has_camera = true;
    ro.pipelined = ctx.threads > 1;
    FramesCsvWriter csv(dir / "frames.csv");
    const VoRunResult vo = run_visual_odometry(ro, [&](const VoFrameResult& f, int i, int n) {
      csv.append(f);
      status(fmt::format("{} VO {}/{}", frontend, i + 1, n));
    });
    write_tum_trajectory(dir / "vo.tum", vo.trajectory(), "camera", "vinav visual odometry, method " + frontend);
    in.vo = &vo;
    nlohmann::json fe = {{"vo", vo_run_json(vo)}};
    fe["estimators"] = run_estimators(in, dir, [&](const std::string& e) { status(frontend + " " + e); });
    result["frontends"][frontend] = fe;
  }
  if (!ctx.keep_worlds) fs::remove_all(world);
  return result;
}

nlohmann::json run_paper_experiment_job(const ExperimentJob& job, const JobContext& ctx) {
  if (job.kind == "sim") return run_sim_job(job, ctx);
  if (job.kind == "features") return run_features_job(job, ctx);
  if (job.kind == "slam") return run_slam_job(job, ctx);
  if (job.kind == "fr1") return run_fr1_job(job, ctx);
  throw std::invalid_argument("unknown job kind '" + job.kind + "'");
}

}  // namespace vinav
