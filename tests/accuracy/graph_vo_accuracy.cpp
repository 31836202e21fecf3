// The graph smoothers fused with VO, end to end through the CLI: `vinav simulate world` 1 Hz ellipse and polygon
// (seeds 1-3) and fr1_xyz with the semi-real IMU (`vinav simulate imu`, seeds 1-3); per world `vinav run --dataset W
// --config PIPE --imu IMU --smoother both` (relative EKF, window, batch) and `--smooth` (RTS over the absolute EKF),
// then `vinav compare`'s figures (compare_runs): ATE RMSE, SE(3) alignment, camera-frame trajectories against
// groundtruth.txt, body-frame ones against the body groundtruth. PIPE: tum_fr1 camera, xsens_mti IMU (its Gauss-Markov
// biases, τ = 100 s), the world's calibration. One world again with the biases modelled as random walks (τ = 0), the
// model that made the window drift before the graph took Gauss-Markov biases. The pose NEES of the filter and the batch
// against the body groundtruth (vinav compare, the 4-DOF start gauge), also with `--init level` on ellipse s1 and
// polygon s1 (the start before the batch start). Prints the tables, asserts their claims.
//
// Worlds and runs go under ./graph_vo_worlds (kept between runs; delete it to run everything again).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/eval/report/compare.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

fs::path config_file(const std::string& rel) { return fs::absolute(test::data_path("../../config/" + rel)); }

struct World {
  std::string path;  // ellipse | polygon | fr1
  int seed = 1;
  std::string name() const { return path + "_s" + std::to_string(seed); }
};

struct Inputs {
  fs::path dataset, imu, pipeline, gt_camera, gt_body;
  std::string calibration;  // extra `vinav run` flag
};

void vinav_ok(const std::string& args) {
  const auto r = test::run_vinav(args, "graph_vo_acc");
  ASSERT_EQ(r.status, 0) << "vinav " << args << "\n" << r.err;
}

Inputs make_inputs(const World& w, const fs::path& root) {
  Inputs in;
  const fs::path dir = root / w.name();
  fs::create_directories(dir);
  in.pipeline = dir / "pipeline.yaml";
  std::ofstream pipe(in.pipeline);
  // A simulated world's camera is its own camera.yaml (the run reads it); the real frames take the TUM fr1 file.
  if (w.path == "fr1") pipe << "camera: " << config_file("cameras/tum_fr1.yaml").string() << "\n";
  pipe << "imu: " << config_file("imus/xsens_mti.yaml").string() << "\n";
  if (w.path == "fr1") {
    in.dataset = test::shared_data_path("tum_fr1_xyz");
    in.imu = dir / "imu.csv";
    if (!fs::exists(in.imu))
      vinav_ok("simulate imu --trajectory " + (in.dataset / "groundtruth.txt").string() + " --seed " +
               std::to_string(w.seed) + " --out " + in.imu.string());
    in.gt_camera = in.gt_body = in.dataset / "groundtruth.txt";  // simulate imu without --calibration: B = C
    in.calibration = " --calibration identity";
  } else {
    in.dataset = dir / "world";
    in.imu = in.dataset / "imu.csv";
    if (!fs::exists(in.dataset / "groundtruth.txt"))
      vinav_ok("simulate world --scenario " + w.path + " --camera-hz 1 --seed " + std::to_string(w.seed) +
               " --quiet --out " + in.dataset.string());
    pipe << "calibration: " << fs::absolute(in.dataset / "calibration.yaml").string() << "\n";
    in.gt_camera = in.dataset / "groundtruth.txt";
    in.gt_body = in.dataset / "groundtruth_body.tum";
  }
  return in;
}

fs::path run(const Inputs& in, const fs::path& out, const std::string& extra) {
  if (!fs::exists(out / "summary.json"))
    vinav_ok("run --dataset " + in.dataset.string() + " --config " + in.pipeline.string() + " --imu " +
             in.imu.string() + in.calibration + " " + extra + " --out " + out.string());
  return out;
}

// ATE RMSE in cm of each trajectory file of a run folder against a reference (vinav compare's figures).
std::map<std::string, double> ate_cm(const fs::path& run_dir, const fs::path& gt) {
  CompareOptions o;
  o.runs = {run_dir};
  o.gt = gt;
  std::map<std::string, double> out;
  const std::vector<RunComparison> runs = compare_runs(o);
  for (const TrajectoryComparison& t : runs.at(0).rows)
    if (t.pairs > 0) out[t.file] = 100.0 * t.ate_rmse;
  return out;
}

struct Row {
  std::string name, model;
  double vo = NAN, ekf_frames = NAN, ekf = NAN, rts = NAN, newest = NAN, lag = NAN, batch = NAN;
  // Pose NEES against the body groundtruth (vinav compare, the 4-DOF start gauge): filter, batch, batch over the
  // filter's data; NAN where not computed (fr1: its groundtruth is not the body's).
  double nees_filter = NAN, nees_batch = NAN, nees_batch_same = NAN;
  // The filter against the batch: the pose NEES (epochs with every direction informed) and the informed-subspace NEES
  // per direction over every epoch (compare_filter.h).
  double fb_pose = NAN, fb_sub = NAN, fb_sub_dirs = NAN;
  int fb_epochs = 0, fb_sub_epochs = 0;
};

// The pose NEES against the body groundtruth of each covariance table of a run folder (vinav compare's figures).
std::map<std::string, double> truth_nees(const fs::path& run_dir, const fs::path& gt, Row* r) {
  CompareOptions o;
  o.runs = {run_dir};
  o.gt = gt;
  std::map<std::string, double> out;
  const RunComparison c = compare_runs(o).at(0);
  if (c.nees.available) {
    if (c.nees.blocks[0].used > 0) r->fb_pose = c.nees.blocks[0].mean;
    r->fb_epochs = c.nees.blocks[0].used;
    const SubspaceNees& s = c.nees.subspace[0];
    r->fb_sub = s.per_dof, r->fb_sub_epochs = s.epochs, r->fb_sub_dirs = static_cast<double>(s.dof_kept) / s.epochs;
  }
  const TruthNees& n = c.truth_nees;
  if (!n.available) return out;
  EXPECT_EQ(n.gauge, TruthGauge::Start) << run_dir;  // auto: visual odometry
  for (const EstimatorTruthNees& e : n.estimators) out[e.table] = e.blocks[0].mean;
  return out;
}

Row measure(const World& w, const Inputs& in, const fs::path& dir, const std::string& model,
            const std::string& imu_config) {
  const fs::path graph = run(in, dir / ("graph" + model), "--smoother both" + imu_config);
  const auto cam = ate_cm(graph, in.gt_camera), body = ate_cm(graph, in.gt_body);
  Row r{w.name(), model, cam.at("vo.tum"), cam.at("fused_frames.tum"), body.at("fused.tum")};
  r.newest = body.at("window.tum");
  r.lag = body.at("window_lag.tum");
  r.batch = body.at("batch.tum");
  const auto nees = truth_nees(graph, in.gt_body, &r);
  if (!nees.empty()) {
    r.nees_filter = nees.at("filter_covariance.csv");
    r.nees_batch = nees.at("batch_covariance.csv");
    r.nees_batch_same = nees.count("batch_filter_data_covariance.csv") ? nees.at("batch_filter_data_covariance.csv")
                                                                       : r.nees_batch;
  }
  return r;
}

TEST(GraphVo, SimulatedWorldsAndFr1) {
  const fs::path root = fs::absolute("graph_vo_worlds");
  std::vector<World> worlds;
  for (const char* p : {"ellipse", "polygon", "fr1"})
    for (int s = 1; s <= 3; ++s) worlds.push_back({p, s});
  std::vector<Row> rows;
  for (const World& w : worlds) {
    const Inputs in = make_inputs(w, root);
    const fs::path dir = root / w.name();
    Row r = measure(w, in, dir, "GM", "");
    r.rts = ate_cm(run(in, dir / "rts", "--smooth"), in.gt_body).at("smoothed.tum");
    rows.push_back(r);
  }
  // The random-walk model on the first world (τ = 0 in a copy of the IMU file).
  {
    const World w = worlds.front();
    const Inputs in = make_inputs(w, root);
    const fs::path rw = root / w.name() / "xsens_rw.yaml";
    std::ifstream src(config_file("imus/xsens_mti.yaml"));
    std::ofstream dst(rw);
    for (std::string line; std::getline(src, line);)
      dst << (line.rfind("gyro_bias_tau:", 0) == 0    ? "gyro_bias_tau: 0.0"
              : line.rfind("accel_bias_tau:", 0) == 0 ? "accel_bias_tau: 0.0"
                                                      : line)
          << "\n";
    dst.close();
    rows.push_back(measure(w, in, root / w.name(), "RW", " --imu-config " + rw.string()));
  }

  std::printf("ATE RMSE cm, SE(3) alignment (camera stamps: VO, EKF fused_frames; IMU rate, body: the rest)\n");
  std::printf("%-12s %-5s %7s %9s %9s %9s %9s %9s %9s\n", "world", "model", "VO", "EKF cam", "EKF imu", "RTS abs",
              "win new", "win lag", "batch");
  for (const Row& r : rows)
    std::printf("%-12s %-5s %7.2f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f\n", r.name.c_str(), r.model.c_str(), r.vo,
                r.ekf_frames, r.ekf, r.rts, r.newest, r.lag, r.batch);
  std::printf("\npose NEES (6-D) against groundtruth_body.tum, 4-DOF start gauge (vinav compare)\n%-12s %-5s %9s %9s "
              "%12s\n",
              "world", "model", "filter", "batch", "batch same");
  for (const Row& r : rows)
    if (!std::isnan(r.nees_filter))
      std::printf("%-12s %-5s %9.2f %9.2f %12.2f\n", r.name.c_str(), r.model.c_str(), r.nees_filter, r.nees_batch,
                  r.nees_batch_same);
  std::printf("\nthe filter's pose NEES against the batch (vinav compare): full 6-D (epochs) and informed subspace per "
              "direction (epochs, mean directions kept)\n");
  for (const Row& r : rows)
    if (!std::isnan(r.nees_filter))
      std::printf("%-12s %-5s %9.2f (%3d) %9.2f (%3d, %.2f)\n", r.name.c_str(), r.model.c_str(), r.fb_pose,
                  r.fb_epochs, r.fb_sub, r.fb_sub_epochs, r.fb_sub_dirs);

  // Claims (Gauss-Markov model, the simulated loops): the window and the batch do not drift.
  double sim_lag = 0, sim_batch = 0, sim_ekf = 0, sim_newest = 0;
  int n = 0;
  for (const Row& r : rows) {
    if (r.model != "GM" || r.name.rfind("fr1", 0) == 0) continue;
    ++n;
    sim_lag += r.lag / 6;
    sim_batch += r.batch / 6;
    sim_ekf += r.ekf / 6;
    sim_newest += r.newest / 6;
    // Measured: within 0.22 cm and 0.15 cm per run.
    EXPECT_NEAR(r.lag, r.batch, 0.5) << r.name << ": the fixed-lag window follows the batch";
    EXPECT_NEAR(r.newest, r.ekf, 0.5) << r.name << ": the newest window state is the filter's";
  }
  for (const Row& r : rows)
    if (r.model == "GM" && r.name.rfind("fr1", 0) == 0)
      EXPECT_LT(r.batch, r.ekf_frames) << r.name << ": on the real frames the batch is below the EKF (not below VO)";
  ASSERT_EQ(n, 6);
  std::printf("CLAIM simulated loops, Gauss-Markov biases (6 runs): mean ATE EKF %.2f, window newest %.2f, window lag "
              "%.2f, batch %.2f cm: batch and window lag below the EKF's\n",
              sim_ekf, sim_newest, sim_lag, sim_batch);
  // Measured 1.08 / 1.02 against the EKF's 1.39 cm (with the batch start; 1.13 / 1.09 against 3.26 before it).
  EXPECT_LT(sim_batch, 1.5) << "measured 1.08 cm";
  EXPECT_LT(sim_lag, 1.5) << "measured 1.02 cm";
  EXPECT_LT(sim_batch, sim_ekf);
  EXPECT_LT(sim_lag, sim_ekf);
  // The two worlds again with the filter started as before the batch start (`--init level`: levelled, v = 0), the
  // start the first NEES script measured.
  std::vector<Row> level;
  for (const World& w : {worlds[0], worlds[3]}) level.push_back(measure(w, make_inputs(w, root), root / w.name(), "LV",
                                                                        " --init level"));
  for (const Row& r : level)
    std::printf("%-12s %-5s %9.2f %9.2f %12.2f   against the batch: %9.2f (%3d) %9.2f (%3d, %.2f)\n", r.name.c_str(),
                r.model.c_str(), r.nees_filter, r.nees_batch, r.nees_batch_same, r.fb_pose, r.fb_epochs, r.fb_sub,
                r.fb_sub_epochs, r.fb_sub_dirs);
  // Claims on the NEES against the truth (GM, the simulated loops).
  double nees_filter = 0, nees_same = 0;
  for (const Row& r : rows) {
    if (r.model != "GM" || r.name.rfind("fr1", 0) == 0) continue;
    EXPECT_FALSE(std::isnan(r.nees_filter)) << r.name << ": no NEES against the truth";
    nees_filter += r.nees_filter / 6, nees_same += r.nees_batch_same / 6;
  }
  ASSERT_EQ(rows[0].name, "ellipse_s1");
  ASSERT_EQ(rows[3].name, "polygon_s1");
  std::printf("CLAIM simulated loops (6 runs), pose NEES against the body truth: filter %.2f, batch over the filter's "
              "data %.2f (against 6); ellipse s1 filter %.2f / batch %.2f, polygon s1 %.2f / %.2f\n",
              nees_filter, nees_same, rows[0].nees_filter, rows[0].nees_batch_same, rows[3].nees_filter,
              rows[3].nees_batch_same);
  std::printf("CLAIM with --init level (the start before the batch start) the first script's figures: ellipse s1 filter "
              "%.2f / batch %.2f, polygon s1 %.2f / %.2f (script 11.53 / 7.73, 29.24 / 4.72); the informed-subspace "
              "NEES against the batch %.2f / %.2f per direction over %d / %d epochs (the full 6-D check: %d / %d)\n",
              level[0].nees_filter, level[0].nees_batch_same, level[1].nees_filter, level[1].nees_batch_same,
              level[0].fb_sub, level[1].fb_sub, level[0].fb_sub_epochs, level[1].fb_sub_epochs, level[0].fb_epochs,
              level[1].fb_epochs);
  EXPECT_NEAR(level[0].nees_filter, 11.53, 0.1);
  EXPECT_NEAR(level[0].nees_batch_same, 7.73, 0.1);
  EXPECT_NEAR(level[1].nees_filter, 29.24, 0.2);
  EXPECT_NEAR(level[1].nees_batch_same, 4.72, 0.1);
  // The informed-subspace NEES uses (nearly) every epoch where the full one uses 5-8, and reads the levelled start
  // over-confident as the truth does: measured 6.42 (74 epochs) and 35.32 (47).
  for (const Row& r : level) {
    EXPECT_GT(r.fb_sub_epochs, 5 * std::max(1, r.fb_epochs)) << r.name;
    EXPECT_GT(r.fb_sub, 3.0) << r.name;
  }
  // With the batch start (the default): the filter near its band against the truth (mean 7.72, measured) and the
  // informed-subspace NEES against the batch near 1 per direction (0.98-2.07); polygon s1 29.24 -> 4.81.
  EXPECT_LT(nees_filter, 9.0);
  EXPECT_LT(nees_same, 9.0);
  EXPECT_LT(rows[3].nees_filter, level[1].nees_filter / 3);
  for (const Row& r : rows)
    if (r.model == "GM" && r.name.rfind("fr1", 0) != 0) EXPECT_LT(r.fb_sub, 2.5) << r.name;
  EXPECT_LT(rows[0].fb_sub, level[0].fb_sub / 2);
  std::printf("CLAIM the batch start brings polygon s1's filter from %.2f to %.2f against the truth and from %.2f to "
              "%.2f per direction against the batch (ellipse s1: %.2f -> %.2f, %.2f -> %.2f)\n",
              level[1].nees_filter, rows[3].nees_filter, level[1].fb_sub, rows[3].fb_sub, level[0].nees_filter,
              rows[0].nees_filter, level[0].fb_sub, rows[0].fb_sub);
  const Row& gm = rows.front();
  const Row& rw = rows.back();
  std::printf("CLAIM %s: the random-walk model (tau 0) against the simulator's Gauss-Markov biases costs the window "
              "%.2f -> %.2f cm (newest), %.2f -> %.2f cm (lag), the batch %.2f -> %.2f cm\n",
              gm.name.c_str(), gm.newest, rw.newest, gm.lag, rw.lag, gm.batch, rw.batch);
  EXPECT_GT(rw.newest, 3 * gm.newest);
  EXPECT_GT(rw.batch, 3 * gm.batch);
}

}  // namespace
}  // namespace vinav
