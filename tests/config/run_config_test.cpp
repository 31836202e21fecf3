// The run loader's calibration rule: fusing the visual odometry with an IMU (an IMU log beside a data set, or a live
// IMU stream) needs a camera-IMU calibration, named by key and where it was looked for; "identity" satisfies it.
// And RunConfig::IsValid: a module's reason under its section's key.
#include "vinav/eval/config/run_config.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "config_test_utils.h"

namespace vinav {
namespace {

using test::write_temp;

/// The message of the std::invalid_argument load_run_config throws ("" when it throws none).
std::string load_error(const RunConfigFiles& files, const std::function<void(RunConfig&)>& flags = {}) {
  try {
    load_run_config(files, flags);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RunConfigCalibration, ALiveImuWithoutACalibrationIsAnErrorNamingTheKeyAndTheConfig) {
  RunConfigFiles files;
  files.live_imu = true;
  std::string what = load_error(files);
  EXPECT_NE(what.find("key 'calibration'"), std::string::npos) << what;
  EXPECT_NE(what.find("not in --config;"), std::string::npos) << what;
  EXPECT_NE(what.find("--calibration identity"), std::string::npos) << what;

  files.pipeline = write_temp("no_calibration.yaml", "features:\n  method: sift\n");
  what = load_error(files);
  EXPECT_NE(what.find("not in " + files.pipeline.string() + ";"), std::string::npos) << what;

  files.calibration = "identity";
  EXPECT_EQ(load_error(files), "");
  files.calibration.clear();
  files.pipeline = write_temp("with_calibration.yaml",
                              "calibration:\n  T_b_c:\n    q_xyzw: [0, 0, 0, 1]\n    p: [0, 0, 0.1]\n  td_s: 0.01\n");
  EXPECT_EQ(load_error(files), "");
  const RunConfig c = load_run_config(files);
  EXPECT_DOUBLE_EQ(c.pipeline.fusion.coupling.td_s, 0.01);
  EXPECT_DOUBLE_EQ(c.pipeline.fusion.coupling.T_b_c.p.z(), 0.1);
}

TEST(RunConfigCalibration, TheVisualOdometryAloneNeedsNone) {
  EXPECT_EQ(load_error(RunConfigFiles{}), "");
  RunConfigFiles files;
  files.dataset = write_temp("set/placeholder", "").parent_path();  // a folder with no calibration.yaml
  EXPECT_EQ(load_error(files), "");
}

TEST(RunConfigCalibration, AnImuLogBesideADataSetNeedsOneAndTheMessageNamesTheDataSetsFile) {
  RunConfigFiles files;
  files.dataset = write_temp("set/placeholder", "").parent_path();
  const std::string what = load_error(files, [](RunConfig& c) { c.imu = "imu.csv"; });
  EXPECT_NE(what.find("key 'calibration'"), std::string::npos) << what;
  EXPECT_NE(what.find((files.dataset / "calibration.yaml").string()), std::string::npos) << what;
  files.calibration = "identity";
  EXPECT_EQ(load_error(files, [](RunConfig& c) { c.imu = "imu.csv"; }), "");
}

TEST(RunConfig, AFlagsBadValueIsReportedUnderItsSectionsKey) {
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.pipeline.vo.ransac.confidence = 1; }),
            "vo.ransac.confidence: expected a number in (0, 1), got 1");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.pipeline.calibration.td_s = 2; }),  // --td 2
            "fusion.coupling.td_s: expected a number in [-1, 1], got 2");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.pipeline.camera.fx = 0; }), "camera.fx: expected a number > 0, got 0");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.max_frames = -1; }), "max_frames: expected an integer >= 0, got -1");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.graph.window_size = 1; }), "--window-size: expected an integer >= 2, got 1");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.graph.huber_probability = 1.0; }),
            "--graph-huber: expected a probability in [0, 1) (0: no robust loss)");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.graph.huber_probability = -0.5; }),
            "--graph-huber: expected a probability in [0, 1) (0: no robust loss)");
  EXPECT_EQ(load_error({}, [](RunConfig& c) { c.poses = "fixes.tum"; }),
            "poses: pose fixes are fused with an IMU log: no imu given");
}

}  // namespace
}  // namespace vinav
