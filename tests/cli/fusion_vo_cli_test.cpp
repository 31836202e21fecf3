// End to end `vinav run --dataset --imu` on a short simulated world made here (4 s of the polygon, 10 Hz camera at
// half resolution, Xsens-grade IMU): the fused trajectory at the camera stamps is no worse than the visual odometry
// alone and the filter's NIS is consistent, with the default coupling (auto: relative for VO; README "Visual odometry
// fused with the IMU" says why), and the run records and prints which coupling auto chose.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

class FusionCli : public ::testing::Test {
 public:
  static fs::path world() { return *dir_ / "world"; }

 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(test::temp_path("fusion_cli", "world"));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // Half the Kinect's resolution keeps rendering and tracking to a few seconds.
    std::ofstream(*dir_ / "camera.yaml") << "name: half_res\nwidth: 320\nheight: 240\nfx: 260.0\nfy: 260.0\n"
                                            "cx: 159.5\ncy: 119.5\ndistortion: [0.0, 0.0, 0.0, 0.0, 0.0]\n";
    const auto sim = test::run_vinav("simulate world --scenario polygon --camera-hz 10 --duration 4 --seed 3 --camera " +
                                         (*dir_ / "camera.yaml").string() + " --quiet --out " + world().string(),
                                     "fusion_cli");
    ASSERT_EQ(sim.status, 0) << sim.err;
    std::ofstream(*dir_ / "pipeline.yaml") << "camera: camera.yaml\nimu: "
                                           << test::data_path("../../config/imus/xsens_mti.yaml").string()
                                           << "\ncalibration: world/calibration.yaml\n";
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* FusionCli::dir_ = nullptr;

double ate_m(const fs::path& gt, const fs::path& est) {
  return compute_ate(read_tum_trajectory(gt).poses, read_tum_trajectory(est).poses, AlignMode::SE3, 0.02).trans.rmse;
}

/// `vinav run --dataset WORLD --config pipeline.yaml --imu WORLD/imu.csv` with extra flags into run_NAME: the VO's and
/// the fused ATE (m), the NIS mean and the summary.
struct FusedRun {
  test::CliRun cli;
  double vo = 0, fused = 0, nis = 0;
  nlohmann::json summary;
};

FusedRun fused_run(const std::string& name, const std::string& flags) {
  FusedRun r;
  const fs::path out = FusionCli::world().parent_path() / ("run_" + name);
  r.cli = test::run_vinav("run --dataset " + FusionCli::world().string() + flags + " --config " +
                              (FusionCli::world().parent_path() / "pipeline.yaml").string() + " --imu " +
                              (FusionCli::world() / "imu.csv").string() + " --out " + out.string(),
                          "fusion_cli");
  if (r.cli.status != 0) return r;
  const fs::path gt = FusionCli::world() / "groundtruth.txt";
  r.vo = ate_m(gt, out / "vo.tum");
  r.fused = ate_m(gt, out / "fused_frames.tum");
  r.summary = nlohmann::json::parse(test::slurp(out / "summary.json"));
  r.nis = r.summary["fusion"]["nis_mean"].get<double>();
  std::cout << name << ": VO ATE " << 100 * r.vo << " cm, fused " << 100 * r.fused << " cm, NIS mean " << r.nis << "\n";
  fs::remove_all(out);
  return r;
}

TEST_F(FusionCli, DefaultCouplingIsRelativeForVoNoWorseThanVoAndConsistent) {
  const std::string coupling = "default";
  const FusedRun run = fused_run(coupling, "");
  ASSERT_EQ(run.cli.status, 0) << run.cli.err;
  const auto& r = run.cli;
  const double vo = run.vo, fused = run.fused, nis = run.nis;
  const nlohmann::json& s = run.summary;
  EXPECT_LE(fused, vo) << coupling << ": fused ATE " << fused << " m, VO " << vo << " m";
  // 6-D epochs after the batch start (3 of them over the last second; 10 from the levelled guess): measured 2.04 (VO
  // 1.02 cm, fused 0.69 cm). The VO's relative covariances are pessimistic
  // for 0.33 s motions on this world (NIS 2-3.4 in every start mode and for 4-8 s worlds): a wide band.
  EXPECT_GT(nis, 1.5) << coupling;
  EXPECT_LT(nis, 12.0) << coupling;
  EXPECT_EQ(s["fusion"]["counts"]["rejected"].get<int>(), 0) << coupling;
  EXPECT_EQ(s["fusion"]["coupling"], "relative");
  EXPECT_EQ(s["fusion"]["coupling_configured"], "auto");
  EXPECT_EQ(s["fusion"]["coupling_reason"], "auto: relative for visual odometry");
  EXPECT_NE(r.err.find("coupling relative (auto: relative for visual odometry)"), std::string::npos) << r.err;
  // The simulated body moves from its first frame: the filter starts from the batch start over the first 3 s.
  EXPECT_NE(s["fusion"]["init"].get<std::string>().find("then batch start: "), std::string::npos) << s["fusion"]["init"];
  EXPECT_GE(s["fusion"]["batch_start"]["motions"].get<int>(), 2) << s["fusion"]["batch_start"];
  EXPECT_EQ(s["config"]["run"]["init_span_s"].get<double>(), 3.0);
}

TEST_F(FusionCli, OffsetCouplingRunsEndToEndFromTheBatchStart) {
  const FusedRun run = fused_run("offset", " --coupling offset");
  ASSERT_EQ(run.cli.status, 0) << run.cli.err;
  const double vo = run.vo, fused = run.fused, nis = run.nis;
  const nlohmann::json& s = run.summary;
  EXPECT_EQ(s["fusion"]["coupling"], "offset");
  EXPECT_EQ(s["fusion"]["coupling_reason"], "as configured");
  // The moving start is solved by the batch start (as with the relative coupling); after it every good frame is an
  // epoch (absolute poses), the first one anchors the offset.
  EXPECT_NE(s["fusion"]["init"].get<std::string>().find("then batch start: "), std::string::npos) << s["fusion"]["init"];
  EXPECT_GE(s["fusion"]["counts"]["applied"].get<int>() + s["fusion"]["counts"]["huber_weighted"].get<int>(), 5);
  // Measured: VO 1.02 cm, fused 0.82 cm (the relative coupling 0.69), NIS mean 3.24.
  EXPECT_GT(nis, 2.0);
  EXPECT_LT(nis, 8.0);
  EXPECT_LE(fused, vo);
}

TEST_F(FusionCli, IteratedEkfRunsEndToEnd) {
  const FusedRun run = fused_run("iterated", " --iterations 3");
  ASSERT_EQ(run.cli.status, 0) << run.cli.err;
  const nlohmann::json& s = run.summary;
  EXPECT_EQ(s["fusion"]["max_iterations"], 3);
  // Measured: fused 0.69 cm, NIS 2.04, as the EKF's (the batch start leaves little to re-linearise on this world).
  // Every applied update is linearised at least twice (the first re-linearisation is always made).
  EXPECT_GE(s["fusion"]["linearisations_mean"].get<double>(), 2.0);
  EXPECT_LE(s["fusion"]["linearisations_mean"].get<double>(), 3.0);
  EXPECT_GT(run.nis, 2.0);
  EXPECT_LT(run.nis, 8.0);
  EXPECT_LE(run.fused, run.vo);
}

TEST_F(FusionCli, InitLevelKeepsTheGuessAndInitBatchIsForVisualOdometry) {
  const fs::path out = FusionCli::world().parent_path() / "run_level";
  const std::string common = " --config " + (FusionCli::world().parent_path() / "pipeline.yaml").string() +
                             " --imu " + (FusionCli::world() / "imu.csv").string() + " --out " + out.string();
  const auto level = test::run_vinav("run --dataset " + FusionCli::world().string() + " --init level" + common,
                                     "fusion_cli");
  ASSERT_EQ(level.status, 0) << level.err;
  const nlohmann::json s = nlohmann::json::parse(test::slurp(out / "summary.json"));
  EXPECT_TRUE(s["fusion"]["batch_start"].is_null());
  EXPECT_EQ(s["fusion"]["init"], "level-from-mean-accel, start pose fixed (gauge)");
  // Fixes start from the first fix: asking for the batch start there is refused, naming the flag.
  const auto fixes = test::run_vinav("run --poses " + (FusionCli::world() / "groundtruth_body.tum").string() +
                                         " --init batch" + common,
                                     "fusion_cli");
  EXPECT_NE(fixes.status, 0);
  EXPECT_NE(fixes.err.find("batch start is for visual odometry"), std::string::npos) << fixes.err;
  fs::remove_all(out);
}

}  // namespace
}  // namespace vinav
