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

FusionCliOptions excerpt_options() {
  FusionCliOptions o;
  o.imu_path = test::data_path("euroc_30s/imu0.csv").string();
  o.poses_path = test::data_path("euroc_30s/fixes_1hz_seed1.tum").string();
  o.quiet = true;
  return o;
}

TEST(FusionRun, WritesTheRunFolder) {
  const auto dir = fresh_dir("files");
  std::filesystem::create_directories(dir);
  write_file_atomically(dir / "summary.json", "{\"frames\": 3}\n");  // as the VO part would have left it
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
  std::ifstream in(dir / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto j = nlohmann::json::parse(ss.str());
  EXPECT_EQ(j["frames"], 3);  // kept
  EXPECT_EQ(j["fusion"]["counts"]["epochs"], 30);
  EXPECT_EQ(j["fusion"]["init"], "first-fix");
}

TEST(FusionRun, OptionsAndBadInputs) {
  FusionCliOptions o = excerpt_options();
  std::string err;
  EXPECT_TRUE(o.IsValid(&err)) << err;
  o.fading = "sometimes";
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_NE(err.find("--fading"), std::string::npos);
  o = excerpt_options();
  o.poses_path = test::data_path("euroc_30s/state_20hz.csv").string();  // not a TUM file
  EXPECT_THROW(run_fusion(o, fresh_dir("bad")), InputError);
  o = excerpt_options();
  o.poses_path.clear();
  EXPECT_THROW(run_fusion(o, fresh_dir("none")), std::invalid_argument);
}

TEST(FusionRun, SmoothWritesTheSmoothedTrajectory) {
  FusionCliOptions o = excerpt_options();
  o.smooth = true;
  const auto dir = fresh_dir("smooth");
  const FusionRunSummary s = run_fusion(o, dir);
  EXPECT_EQ(s.json["smoothed"], true);
  const TumTrajectory fwd = read_tum_trajectory(dir / "fused.tum"), sm = read_tum_trajectory(dir / "smoothed.tum");
  ASSERT_EQ(sm.poses.size(), fwd.poses.size());
  EXPECT_EQ(sm.poses.front().t, fwd.poses.front().t);
  EXPECT_GT((sm.poses[100].p - fwd.poses[100].p).norm(), 1e-6);  // corrected where later fixes tell more
  o.coupling = "relative";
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
  FusionCliOptions o = excerpt_options();
  o.poses_path = fixes.string();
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
  FusionCliOptions o = excerpt_options();
  o.fading = "group";
  o.coupling = "relative";
  o.init_state = test::data_path("euroc_30s/state_20hz.csv").string();
  const FusionRunSummary s = run_fusion(o, fresh_dir("group"));
  EXPECT_EQ(s.coasting, 1);
  EXPECT_EQ(s.json["fading"], "group");
  EXPECT_EQ(s.json["init"], "first-fix+init-state");
}

}  // namespace
}  // namespace vinav
