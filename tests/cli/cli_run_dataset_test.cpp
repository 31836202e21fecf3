// `vinav run` on data sets that describe themselves (camera.yaml, imu.yaml, calibration.yaml), the calibration rule
// of fusion, visual outages (--drop-frames) and a run stopped by a bad frame (what it keeps on disk).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/eval/config/config.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::slurp;
using test::temp_path;
using test::vinav;
nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

// The measurements the batch start solved before the filter began (0 without one).
int measurements_in_batch_start(const nlohmann::json& s) {
  const nlohmann::json& b = s["fusion"]["batch_start"];
  return b.is_null() ? 0 : b["measurements_used"].get<int>();
}

/// One small simulated world for the whole suite (4 s of the paper's line at 2 Hz: 9 frames, 100 Hz IMU).
class RunOnSimWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new fs::path(temp_path("world"));
    fs::remove_all(*world_);
    const CliRun r = vinav("simulate world --scenario line --camera-hz 2 --seed 1 --quiet --out " + world_->string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*world_);
    delete world_;
  }
  static const fs::path& world() { return *world_; }
  static fs::path* world_;
};
fs::path* RunOnSimWorld::world_ = nullptr;

TEST_F(RunOnSimWorld, TheWorldsOwnFilesReadBackToWhatItWasMadeWith) {
  const nlohmann::json p = nlohmann::json::parse(slurp(world() / "parameters.json"));
  const CameraModel cam = load_camera(world() / "camera.yaml");
  EXPECT_EQ(cam.fx, p["camera"]["fx"].get<double>());
  EXPECT_EQ(cam.width, p["camera"]["width"].get<int>());
  EXPECT_EQ(cam.depth_scale, p["camera"]["depth_scale"].get<double>());
  const ImuNoiseParams imu = load_imu(world() / "imu.yaml");
  EXPECT_EQ(imu.gyro_noise_density, p["imu"]["gyro_noise_density"].get<double>());
  EXPECT_EQ(imu.rate_hz, p["imu"]["rate_hz"].get<double>());
  const CameraImuCalibration cal = load_calibration(world() / "calibration.yaml");
  EXPECT_EQ(cal.T_b_c.p.z(), p["calibration"]["T_b_c"]["p"][2].get<double>());
  EXPECT_EQ(cal.td_s, p["calibration"]["td_s"].get<double>());
}

TEST_F(RunOnSimWorld, ReadsTheDataSetsFilesAndSaysWhichOnStderr) {
  const fs::path out = temp_path("self");
  const CliRun r = vinav("run --dataset " + world().string() + " --imu " + (world() / "imu.csv").string() +
                         " --single-thread --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"camera.yaml", "imu.yaml", "calibration.yaml"})
    EXPECT_NE(r.err.find((world() / f).string() + " (data set)"), std::string::npos) << f << "\n" << r.err;
  const nlohmann::json s = summary(out);
  EXPECT_EQ(s["method"]["camera"], load_camera(world() / "camera.yaml").name);
  int described = 0;
  for (const auto& in : s["inputs"]) described += in.value("origin", "") == "data set" ? 1 : 0;
  EXPECT_EQ(described, 3) << s["inputs"].dump();
  // The effective configuration is recorded and loads back: it carries the data set's calibration.
  const fs::path effective = out / "effective.yaml";
  std::ofstream(effective) << s["config"]["pipeline"].get<std::string>();
  EXPECT_EQ(load_pipeline(effective).calibration.T_b_c.p, load_calibration(world() / "calibration.yaml").T_b_c.p);
  // Every frame reaches the filter: the default coupling is relative for VO, so each frame after the first is one
  // epoch (a motion from its predecessor) or a motion of the batch start (the world moves from its first frame on);
  // the first frame is only the reference of the second.
  const auto& counts = s["fusion"]["counts"];
  EXPECT_EQ(s["fusion"]["coupling"], "relative");
  EXPECT_EQ(counts["epochs"].get<int>() + counts["skipped_measurements"].get<int>() + measurements_in_batch_start(s),
            9 - 1)
      << counts.dump();
  EXPECT_TRUE(s["fusion"]["metrics"].contains("ate")) << s["fusion"].dump();
  EXPECT_TRUE(fs::exists(out / "fused.tum"));
  fs::remove_all(out);
}

TEST_F(RunOnSimWorld, CameraAndConfigFlagsBeatTheDataSetsFiles) {
  const fs::path out = temp_path("override"), cfg = temp_path("pipe.yaml");
  const std::string cam = test::data_path("../../config/cameras/kinect_v1_default.yaml").string();
  std::ofstream(cfg) << "calibration:\n  td_s: 0.25\n";
  const CliRun r = vinav("run --dataset " + world().string() + " --camera " + cam + " --config " + cfg.string() +
                         " --max-frames 2 --quiet --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json s = summary(out);
  EXPECT_EQ(s["method"]["camera"], "kinect_v1_default");
  const fs::path effective = out / "effective.yaml";
  std::ofstream(effective) << s["config"]["pipeline"].get<std::string>();
  const PipelineConfig used = load_pipeline(effective);
  EXPECT_EQ(used.calibration.td_s, 0.25);                 // --config's, not calibration.yaml's
  EXPECT_EQ(used.imu.gyro_noise_density, load_imu(world() / "imu.yaml").gyro_noise_density);  // the data set's
  fs::remove_all(out);
  fs::remove(cfg);
}

TEST_F(RunOnSimWorld, FusingWithoutACalibrationIsAnErrorUnlessIdentityIsAsked) {
  // A copy of the world without its calibration.yaml.
  const fs::path bare = temp_path("bare"), out = temp_path("bare_out");
  fs::remove_all(bare);
  fs::copy(world(), bare, fs::copy_options::recursive);
  fs::remove(bare / "calibration.yaml");
  const std::string base = "run --dataset " + bare.string() + " --imu " + (bare / "imu.csv").string() +
                           " --max-frames 3 --quiet --out " + out.string();
  CliRun r = vinav(base);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("key 'calibration'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--calibration identity"), std::string::npos) << r.err;
  r = vinav(base + " --calibration identity");
  EXPECT_EQ(r.status, 0) << r.err;
  r = vinav(base + " --calibration " + (world() / "calibration.yaml").string());
  EXPECT_EQ(r.status, 0) << r.err;
  fs::remove_all(bare);
  fs::remove_all(out);
}

TEST_F(RunOnSimWorld, DroppedFramesAreAVisualOutage) {
  const fs::path out = temp_path("drop");
  const CliRun r = vinav("run --dataset " + world().string() + " --imu " + (world() / "imu.csv").string() +
                         " --drop-frames 1.2:2.2 --drop-frames 3.9:9 --quiet --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json s = summary(out);
  // Frames at 0, 0.5, ... 4 s: 1.5 and 2.0 fall in the first window, 4.0 in the second.
  EXPECT_EQ(s["counts"]["dropped_frames"], 3);
  EXPECT_EQ(s["counts"]["frames"], 6);
  EXPECT_EQ(read_tum_trajectory(out / "vo.tum").poses.size(), 6u);
  EXPECT_EQ(s["config"]["run"]["drop_frames_s"].size(), 2u);
  EXPECT_TRUE(fs::file_size(out / "trajectory.png") > 10000);  // truth, VO, fused, outages (looked at by eye)
  const auto& counts = s["fusion"]["counts"];
  EXPECT_EQ(counts["epochs"].get<int>() + counts["skipped_measurements"].get<int>() + measurements_in_batch_start(s),
            6 - 1)
      << counts.dump();
  EXPECT_NE(vinav("run --dataset " + world().string() + " --drop-frames 3:1 --out " + out.string()).err.find("3:1"),
            std::string::npos);
  fs::remove_all(out);
}

TEST(RunStoppedByABadFrame, KeepsTheGoodFramesPosesAndNamesTheFile) {
  // The committed fr1_xyz excerpt with its 8th colour image overwritten by garbage.
  const fs::path data = temp_path("corrupt"), out = temp_path("corrupt_out");
  fs::remove_all(data);
  fs::copy(test::data_path("tum_fr1_xyz_20"), data, fs::copy_options::recursive);
  std::vector<fs::path> rgb;
  for (const auto& e : fs::directory_iterator(data / "rgb")) rgb.push_back(e.path());
  std::sort(rgb.begin(), rgb.end());
  std::ofstream(rgb[7], std::ios::trunc) << "not a png";
  const std::string camera = test::data_path("../../config/cameras/tum_fr1.yaml").string();
  const CliRun r = vinav("run --dataset " + data.string() + " --camera " + camera + " --quiet --out " + out.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find(rgb[7].filename().string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("failed to decode"), std::string::npos) << r.err;
  EXPECT_EQ(read_tum_trajectory(out / "vo.tum").poses.size(), 7u);  // every frame before the bad one
  const nlohmann::json s = summary(out);
  EXPECT_NE(s["error"].get<std::string>().find(rgb[7].filename().string()), std::string::npos);
  EXPECT_EQ(s["counts"]["frames_done"], 7);
  // With --skip-bad the run goes on and counts the frame as failed.
  const CliRun skip =
      vinav("run --dataset " + data.string() + " --camera " + camera + " --skip-bad --quiet --out " + out.string());
  ASSERT_EQ(skip.status, 0) << skip.err;
  EXPECT_EQ(summary(out)["counts"]["failed_frames"], 1);
  EXPECT_EQ(read_tum_trajectory(out / "vo.tum").poses.size(), 19u);
  fs::remove_all(data);
  fs::remove_all(out);
}

}  // namespace
}  // namespace vinav
