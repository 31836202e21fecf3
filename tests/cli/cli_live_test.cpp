// `vinav live` end to end under fakenect: a recorded simulated room replayed as a Kinect, the run folder and the
// recording written while running, and `vinav run --dataset` on the recording reproducing the live VO exactly.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "fakenect_world.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vinav_cli_live_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(CliLive, KinectUnderFakenectRecordsAndReplaysDeterministically) {
  if (!test::fakenect_installed()) GTEST_SKIP() << "fakenect is not installed at " << VINAV_FAKENECT_DIR;
  const fs::path dump = fresh("dump"), out = fresh("run"), replay = fresh("replay"), end_line = fresh("stdout");
  constexpr int kFrames = 12;
  test::write_fakenect_world(dump, kFrames, live::default_kinect_v1_calibration());

  // fakenect ends its recording like an unplugged device: exit 1, with everything written and the reason given.
  const int rc = test::run_under_fakenect(
      dump, {"/bin/sh", "-c",
             std::string(VINAV_BINARY) + " live --kinect --out " + out.string() +
                 " --record --queue 100 --pair-gap 15 --quiet > " + end_line.string()});
  // No drops: the replay compares every frame. Colour and depth pair by their device times (1 ms apart in the
  // recording), so how late fakenect hands an image over on a busy machine does not lose it; within 15 ms they are
  // also the pairs that TUM's association (20 ms, nearest first) finds again offline.
  EXPECT_EQ(rc, 1);
  nlohmann::json summary;
  std::ifstream(out / "summary.json") >> summary;
  EXPECT_TRUE(summary["device_failed"].get<bool>());
  EXPECT_NE(summary["ended"].get<std::string>().find("stopped delivering"), std::string::npos) << summary.dump(2);
  const auto frames = summary["counts"]["frames_processed"].get<int>();
  EXPECT_EQ(frames, kFrames) << summary.dump(2);
  EXPECT_EQ(summary["counts"]["frames_dropped"].get<int>() + frames, summary["counts"]["camera_frames"].get<int>());
  EXPECT_FALSE(summary["latency"]["ms_latency"].is_null());
  // Nothing lost in the driver either: every image paired, the driver's queue as deep as --queue.
  const auto& driver = summary["source_counts"]["camera"];
  EXPECT_EQ(driver["pairs"].get<int>(), kFrames) << driver.dump();
  EXPECT_EQ(driver["dropped_in_driver_queue"].get<int>(), 0) << driver.dump();
  EXPECT_EQ(driver["unpaired_images"].get<int>(), 0) << driver.dump();
  // The end line gives the drops apart, as summary.json does.
  const std::string printed = test::slurp(end_line);
  EXPECT_NE(printed.find("vinav live: " + std::to_string(kFrames) + " frames processed, " +
                         std::to_string(summary["counts"]["frames_failed"].get<int>()) + " failed; dropped: " +
                         std::to_string(summary["counts"]["frames_dropped"].get<int>()) +
                         " by the pipeline, 0 in the driver's queue, 0 images unpaired;"),
            std::string::npos)
      << printed;
  fs::remove(end_line);

  nlohmann::json note;
  std::ifstream(out / "recording" / "recording.json") >> note;
  EXPECT_EQ(note["ended"], summary["ended"]);
  EXPECT_EQ(note["frames"].get<int>(), summary["counts"]["camera_frames"].get<int>());
  EXPECT_EQ(note["accelerometer_samples"].get<int>(), kFrames);
  for (const char* f : {"rgb.txt", "depth.txt", "accelerometer.txt", "camera.yaml", "calibration.yaml"})
    EXPECT_TRUE(fs::exists(out / "recording" / f)) << f;

  // Replaying the recording offline gives the live VO, pose for pose.
  const test::CliRun r =
      test::run_vinav("run --dataset " + (out / "recording").string() + " --out " + replay.string() + " --quiet",
                      "cli_live");  // no flags: the recording's camera.yaml is used
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const TumTrajectory live_vo = read_tum_trajectory(out / "vo.tum");
  const TumTrajectory replay_vo = read_tum_trajectory(replay / "vo.tum");
  ASSERT_EQ(live_vo.poses.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(live_vo.poses.size(), replay_vo.poses.size());
  for (size_t i = 0; i < live_vo.poses.size(); ++i) {
    EXPECT_EQ(live_vo.poses[i].t, replay_vo.poses[i].t);
    EXPECT_LT((live_vo.poses[i].p - replay_vo.poses[i].p).norm(), 2e-9) << i;  // 9 decimals in both files
    EXPECT_LT(live_vo.poses[i].q.angularDistance(replay_vo.poses[i].q), 1e-9) << i;
  }
  // The camera moved 2.24 cm per recorded frame.
  EXPECT_NEAR(live_vo.poses.back().p.norm(), 0.0224 * (kFrames - 1), 0.02);
  fs::remove_all(dump);
}

TEST(CliLive, AnImuWithoutACalibrationIsRefusedBeforeAnyDeviceIsOpened) {
  const fs::path out = fresh("no_calibration");
  const test::CliRun r = test::run_vinav("live --kinect --imu csv:- --quiet --out " + out.string(), "cli_live");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("key 'calibration'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--calibration identity"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

}  // namespace
}  // namespace vinav
