// run_fusion on the EuRoC excerpt: the run folder's fused.tum, fused_frames.tum, filter.csv, summary.json.
#include "vinav/eval/run/fusion_run.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_utils.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("vinav_fusion_test_" + name);
  std::filesystem::remove_all(d);
  return d;
}

std::vector<std::string> lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

RunConfig excerpt_options() {
  RunConfig o = default_run_config();
  o.imu = test::data_path("euroc_30s/imu0.csv");
  o.poses = test::data_path("euroc_30s/fixes_1hz_seed1.tum");
  return o;
}

/// A copy of a text file with one line replaced by `bad` (1-based line number).
std::filesystem::path copy_with_bad_line(const std::filesystem::path& src, const std::string& name, size_t line_no,
                                         const std::string& bad) {
  const auto dst = std::filesystem::temp_directory_path() / ("vinav_fusion_test_" + name);
  std::ifstream in(src);
  std::ofstream out(dst);
  size_t n = 0;
  for (std::string l; std::getline(in, l);) out << (++n == line_no ? bad : l) << "\n";
  return dst;
}

TEST(FusionRun, WritesTheRunFolder) {
  const auto dir = fresh_dir("files");
  std::filesystem::create_directories(dir);
  const FusionRunSummary s = run_fusion(excerpt_options(), dir);
  EXPECT_EQ(s.epochs, 30);
  EXPECT_EQ(s.rejected, 0);
  EXPECT_GT(s.nis_mean, 1.0);
  const TumTrajectory fused = read_tum_trajectory(dir / "fused.tum");
  EXPECT_EQ(fused.frame, "body (IMU) B in world W");
  EXPECT_GT(fused.poses.size(), 6000u);  // IMU rate over ~30 s
  EXPECT_EQ(read_tum_trajectory(dir / "fused_frames.tum").poses.size(), 30u);
  EXPECT_EQ(s.epoch_reports.size(), 30u);
  const auto csv = lines(dir / "filter.csv");
  ASSERT_EQ(csv.size(), 31u);
  EXPECT_EQ(csv[0].rfind("t,nis,dof,gated,lambda,sigma_p_x", 0), 0u);
  int commas = 0;
  for (char c : csv[1]) commas += c == ',';
  EXPECT_EQ(commas, 4 + 15 + 5);
  // summary.json is the whole run's (run_pipeline writes it once); the fusion returns its part.
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_EQ(s.json["counts"]["epochs"], 30);
  EXPECT_EQ(s.json["init"], "first-fix");
  // The default coupling (auto) takes the absolute model for pose fixes, and says so.
  EXPECT_EQ(s.json["coupling"], "absolute");
  EXPECT_EQ(s.json["coupling_configured"], "auto");
  EXPECT_EQ(s.json["coupling_reason"], "auto: absolute for pose fixes");
  EXPECT_EQ(s.json["gyro_noise_scale"], 1.0);  // one set of defaults: the IMU file's densities as they are
  EXPECT_EQ(s.fused_frames.size(), 30u);
}

TEST(FusionRun, OptionsAndBadInputs) {
  RunConfig o = excerpt_options();
  std::string err;
  EXPECT_TRUE(o.IsValid(&err)) << err;
  o.pose_sigma_m = 0;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_NE(err.find("pose_sigma_m"), std::string::npos);
  EXPECT_THROW(run_fusion(o, fresh_dir("sigma")), std::invalid_argument);
  o = excerpt_options();
  o.poses = test::data_path("euroc_30s/state_20hz.csv");  // not a TUM file
  EXPECT_THROW(run_fusion(o, fresh_dir("bad")), InputError);
  o = excerpt_options();
  o.poses.clear();
  EXPECT_THROW(run_fusion(o, fresh_dir("none")), std::invalid_argument);
}

TEST(FusionRun, SmoothWritesTheSmoothedTrajectory) {
  RunConfig o = excerpt_options();
  o.pipeline.fusion.smooth = true;
  const auto dir = fresh_dir("smooth");
  const FusionRunSummary s = run_fusion(o, dir);
  EXPECT_EQ(s.json["smoothed"], true);
  const TumTrajectory fwd = read_tum_trajectory(dir / "fused.tum"), sm = read_tum_trajectory(dir / "smoothed.tum");
  ASSERT_EQ(sm.poses.size(), fwd.poses.size());
  EXPECT_EQ(sm.poses.front().t, fwd.poses.front().t);
  EXPECT_GT((sm.poses[100].p - fwd.poses[100].p).norm(), 1e-6);  // corrected where later fixes tell more
  o.pipeline.fusion.coupling.mode = CouplingOptions::Mode::Relative;
  EXPECT_THROW(run_fusion(o, fresh_dir("smooth_rel")), std::invalid_argument);
}

TEST(FusionRun, FixesOutsideTheImuLogAreDroppedOrAnError) {
  const auto fixes = fresh_dir("outside_fixes.tum");
  const std::vector<std::string> rows = lines(test::data_path("euroc_30s/fixes_1hz_seed1.tum"));
  {  // a fix 10 s before the IMU log starts: dropped and counted; the filter starts at the first fix inside
    std::ofstream out(fixes);
    out << rows[0] << "\n1403715264.012143104 0.88 2.19 0.95 0.8235 0.1112 0.5512 -0.0739\n";
    for (size_t i = 1; i < rows.size(); ++i) out << rows[i] << "\n";
  }
  RunConfig o = excerpt_options();
  o.poses = fixes;
  const auto dir = fresh_dir("outside");
  const FusionRunSummary s = run_fusion(o, dir);
  EXPECT_EQ(s.epochs, 30);
  EXPECT_EQ(s.json["counts"]["measurements_outside_imu"], 1);
  std::ofstream(fixes) << "1403715999.0 0 0 0 0 0 0 1\n";  // no fix inside the log
  try {
    run_fusion(o, fresh_dir("outside2"));
    ADD_FAILURE() << "fixes that miss the IMU log must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inside the IMU log's span"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside_fixes.tum"), std::string::npos) << e.what();
  }
  std::filesystem::remove(fixes);
}

TEST(FusionRun, FadingGroupAndRelativeRun) {
  RunConfig o = excerpt_options();
  o.pipeline.fusion.filter.fading.mode = FadingOptions::Mode::PerGroup;
  o.pipeline.fusion.coupling.mode = CouplingOptions::Mode::Relative;
  o.init_state = test::data_path("euroc_30s/state_20hz.csv");
  const FusionRunSummary s = run_fusion(o, fresh_dir("group"));
  EXPECT_EQ(s.coasting, 1);
  EXPECT_EQ(s.json["fading"], "group");
  EXPECT_EQ(s.json["init"], "first-fix+init-state");
}

TEST(FusionRun, SkipBadReachesTheImuAndFixReaders) {
  RunConfig o = excerpt_options();
  o.imu = copy_with_bad_line(test::data_path("euroc_30s/imu0.csv"), "bad_imu.csv", 50, "1403715274,0.1,abc,0,0,0,9.8");
  try {
    run_fusion(o, fresh_dir("bad_imu"));
    ADD_FAILURE() << "a malformed IMU line must be an error without skip_bad";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_imu.csv:50"), std::string::npos) << e.what();
  }
  o.poses = copy_with_bad_line(test::data_path("euroc_30s/fixes_1hz_seed1.tum"), "bad_fixes.tum", 5, "1 2 3");
  o.skip_bad = true;
  const FusionRunSummary s = run_fusion(o, fresh_dir("skip_bad"));
  EXPECT_EQ(s.json["counts"]["imu_bad_records_skipped"], 1);
  EXPECT_EQ(s.json["counts"]["fix_bad_records_skipped"], 1);
  EXPECT_NE(s.json["imu_first_bad_record"].get<std::string>().find("bad_imu.csv:50"), std::string::npos);
  std::filesystem::remove(o.imu);
  std::filesystem::remove(o.poses);
}

}  // namespace
}  // namespace vinav
