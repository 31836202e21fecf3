// End-to-end tests of `vinav simulate world` and `vinav simulate imu`: the data set reads back as a TUM folder
// with an EuRoC IMU log, ground truth agrees with the IMU, runs repeat for a seed, bad input fails clearly.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "vinav/eval/config/config.h"
#include "vinav/frontend/rgbd_images.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/tum_dataset.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int code = 0;
  std::string output;
};

CommandResult run(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("vinav_sim_cli_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(VINAV_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  CommandResult r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  fs::remove(log);
  return r;
}

class SimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vinav_simcli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SimCli, WorldWritesATumFolderThatReadsBack) {
  const fs::path out = dir_ / "line";
  const CommandResult r = run("simulate world --scenario line --camera-hz 1 --seed 3 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const TumDataset ds = load_tum_dataset(out);
  EXPECT_EQ(ds.frames.size(), 5u);  // 4 s at 1 Hz, both ends
  EXPECT_EQ(ds.unpaired_rgb, 0);
  ASSERT_TRUE(ds.groundtruth.has_value());
  const cv::Mat rgb = load_rgb(ds.frames[3]), depth = load_depth(ds.frames[3]);
  EXPECT_EQ(rgb.size(), cv::Size(640, 480));
  EXPECT_GT(cv::countNonZero(depth), 640 * 480 / 3);
  // Ground truth has every camera stamp exactly.
  for (const auto& f : ds.frames) {
    bool found = false;
    for (const auto& p : ds.groundtruth->poses) found |= (p.t == f.t_rgb);
    EXPECT_TRUE(found) << f.t_rgb;
  }
  const ImuLog imu = read_imu_csv(out / "imu.csv");
  EXPECT_EQ(imu.samples.size(), 401u);  // 4 s at 100 Hz
  EXPECT_TRUE(fs::exists(out / "parameters.json"));
  EXPECT_TRUE(fs::exists(out / "calibration.yaml"));
  EXPECT_TRUE(fs::exists(out / "imu_biases.csv"));
  EXPECT_TRUE(fs::exists(out / "groundtruth_body.tum"));
}

TEST_F(SimCli, WorldIsDeterministicForASeed) {
  const std::string common = "simulate world --scenario line --duration 1 --camera-hz 1 --quiet --seed 5 --out ";
  ASSERT_EQ(run(common + (dir_ / "a").string()).code, 0);
  ASSERT_EQ(run(common + (dir_ / "b").string()).code, 0);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (const char* f : {"rgb.txt", "groundtruth.txt", "imu.csv", "imu_biases.csv"})
    EXPECT_EQ(bytes(dir_ / "a" / f), bytes(dir_ / "b" / f)) << f;
  for (const auto& e : fs::directory_iterator(dir_ / "a" / "rgb"))
    EXPECT_EQ(bytes(e.path()), bytes(dir_ / "b" / "rgb" / e.path().filename())) << e.path();
  for (const auto& e : fs::directory_iterator(dir_ / "a" / "depth"))
    EXPECT_EQ(bytes(e.path()), bytes(dir_ / "b" / "depth" / e.path().filename())) << e.path();
}

TEST_F(SimCli, WorldWithTheFrameDisparityErrorRecordsItAndChangesOnlyTheDepth) {
  const std::string common = "simulate world --scenario line --duration 1 --camera-hz 1 --quiet --seed 5 --out ";
  ASSERT_EQ(run(common + (dir_ / "a").string()).code, 0);
  const CommandResult r = run(common + (dir_ / "e").string() + " --frame-disparity-sigma 7.6e-3,6.5e-3,14.9e-3");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir_ / "e" / "parameters.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["depth_model"]["frame_disparity_sigma"], nlohmann::json({7.6e-3, 6.5e-3, 14.9e-3}));
  // The world's camera.yaml tells a run of it the error its depth has (and the default world's tells none).
  EXPECT_EQ(load_camera(dir_ / "e" / "camera.yaml").frame_disparity_sigma, (std::array<double, 3>{7.6e-3, 6.5e-3, 14.9e-3}));
  EXPECT_EQ(load_camera(dir_ / "a" / "camera.yaml").frame_disparity_sigma, (std::array<double, 3>{0, 0, 0}));
  auto bytes = [](const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  int depth_differs = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "a" / "rgb"))
    EXPECT_EQ(bytes(e.path()), bytes(dir_ / "e" / "rgb" / e.path().filename())) << e.path();
  for (const auto& e : fs::directory_iterator(dir_ / "a" / "depth"))
    depth_differs += bytes(e.path()) != bytes(dir_ / "e" / "depth" / e.path().filename());
  EXPECT_GT(depth_differs, 0);
  const CommandResult bad = run(common + (dir_ / "x").string() + " --frame-disparity-sigma 1e-3,-1e-3,0");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("frame_disparity_tilt_x_sigma"), std::string::npos) << bad.output;
}

TEST_F(SimCli, WorldRejectsBadInputWithAClearMessage) {
  CommandResult r = run("simulate world --scenario circle --out " + (dir_ / "x").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("circle"), std::string::npos) << r.output;
  std::ofstream(dir_ / "w.csv") << "x,y\n0,0\n1,abc\n";
  r = run("simulate world --scenario " + (dir_ / "w.csv").string() + " --out " + (dir_ / "y").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("w.csv:3"), std::string::npos) << r.output;
  r = run("simulate world --scenario line --duration 50 --out " + (dir_ / "z").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("does not fit"), std::string::npos) << r.output;
}

TEST_F(SimCli, ImuFromATrajectoryFileMatchesTheWorldImu) {
  // The world's exact IMU, and `simulate imu` on the world's body ground truth: the same motion.
  const fs::path w = dir_ / "w";
  ASSERT_EQ(run("simulate world --scenario polygon --duration 12 --camera-hz 0.25 --no-imu-noise --quiet --out " + w.string()).code, 0);
  const fs::path imu_csv = dir_ / "imu.csv";
  const CommandResult r = run("simulate imu --trajectory " + (w / "groundtruth_body.tum").string() +
                              " --no-noise --quiet --smoothing 0.05 --out " + imu_csv.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const ImuLog a = read_imu_csv(w / "imu.csv"), b = read_imu_csv(imu_csv);
  ASSERT_GT(b.samples.size(), 1000u);
  ASSERT_EQ(a.samples.front().t, b.samples.front().t);
  double se_g = 0, se_a = 0;
  int n = 0;
  for (size_t k = 100; k + 100 < b.samples.size(); ++k) {  // away from the spline's ends
    ASSERT_EQ(a.samples[k].t, b.samples[k].t);
    se_g += (a.samples[k].gyro - b.samples[k].gyro).squaredNorm();
    se_a += (a.samples[k].accel - b.samples[k].accel).squaredNorm();
    ++n;
  }
  EXPECT_LT(std::sqrt(se_g / n), 2e-3);
  EXPECT_LT(std::sqrt(se_a / n), 2e-2);
  EXPECT_NE(run("simulate imu --trajectory " + (dir_ / "none.tum").string() + " --out x.csv").code, 0);
}

}  // namespace
}  // namespace vinav
