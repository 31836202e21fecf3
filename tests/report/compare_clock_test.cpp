// `vinav compare` on a run whose camera and IMU clocks differ by td (t_imu = t_cam + td, summary.json): the
// camera-clock files (vo.tum, fused_frames.tum) and the IMU-clock ones (fused.tum, the covariance tables) are each
// compared with the reference moved onto their clock, so an exact estimate on either clock scores zero.
#include <gtest/gtest.h>

#include <fstream>

#include "temp_files.h"
#include "vinav/eval/report/compare.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::compare_clock_test {  // named: the report tests build as one unity source
namespace {

constexpr Timestamp kT0 = 100'000'000'000;  // 100 s
constexpr Timestamp kStep = 50'000'000;     // 20 Hz
constexpr double kTd = 0.04;                // s
constexpr Timestamp kTdNs = 40'000'000;

// The truth on the camera clock: 1 m/s along a circle of 2 m radius (a time shift is no rigid motion of it).
StampedPose truth_at(Timestamp t_cam) {
  const double s = (t_cam - kT0) * 1e-9, a = s / 2.0;
  return {t_cam, so3_exp(Vec3(0, 0, a)), Vec3(2 * std::sin(a), 2 - 2 * std::cos(a), 0.5)};
}

// A run folder: vo.tum on the camera clock, fused.tum and filter_covariance.csv on the IMU clock, all exact.
std::filesystem::path write_run(const std::filesystem::path& dir) {
  std::vector<StampedPose> cam, imu;
  std::vector<StateWithCovariance> rows;
  for (int k = 0; k <= 200; ++k) {
    const Timestamp t = kT0 + k * kStep;
    cam.push_back(truth_at(t));
    StampedPose p = truth_at(t);
    p.t = t + kTdNs;  // the same instant on the IMU clock
    imu.push_back(p);
    if (k > 0 && k % 20 == 0) {
      NavState x;
      x.t = p.t, x.q = p.q, x.p = p.p;
      rows.push_back({x, Mat15::Identity() * 1e-4});
    }
  }
  const auto run = dir / "run";
  std::filesystem::create_directories(run);
  write_tum_trajectory(run / "vo.tum", cam, "camera C", "synthetic");
  write_tum_trajectory(run / "fused.tum", imu, "body (IMU) B in world W", "synthetic");
  write_state_covariance_csv(run / "filter_covariance.csv", rows, {"synthetic filter"});
  std::ofstream(run / "summary.json") << R"({"fusion": {"td_s": 0.04, "measurements": "pose fixes"}})";
  std::vector<StampedPose> ref = cam;
  write_tum_trajectory(dir / "groundtruth_body.tum", ref, "body (IMU) B in world W", "synthetic truth");
  return run;
}

double ate_of(const RunComparison& r, const std::string& file) {
  for (const TrajectoryComparison& c : r.rows)
    if (c.file == file) return c.ate_rmse;
  ADD_FAILURE() << "no row for " << file;
  return -1;
}

TEST(CompareClocks, EachFileIsComparedWithTheReferenceOnItsOwnClock) {
  const test::TempDir tmp;
  const auto run = write_run(tmp.path());
  CompareOptions o;
  o.runs = {run};
  o.gt = tmp.path() / "groundtruth_body.tum";  // a TUM file: the camera clock by default
  o.align = AlignMode::None;
  o.nees_gauge = TruthGauge::None;
  const std::vector<RunComparison> r = compare_runs(o);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].td_s, kTd);
  EXPECT_LT(ate_of(r[0], "vo.tum"), 1e-6);
  EXPECT_LT(ate_of(r[0], "fused.tum"), 1e-6);
  ASSERT_TRUE(r[0].truth_nees.available) << r[0].truth_nees.note;
  EXPECT_LT(r[0].truth_nees.estimators[0].blocks[0].mean, 1e-6);
  EXPECT_NE(compare_markdown(r, o).find("Clocks: the reference is on the camera clock; td = 0.04 s"),
            std::string::npos);
  // Told (wrongly) that the reference is on the IMU clock, every file is compared 40 ms off (4-5 cm at 1 m/s).
  o.gt_clock = CompareOptions::Clock::Imu;
  const std::vector<RunComparison> wrong = compare_runs(o);
  EXPECT_GT(ate_of(wrong[0], "fused.tum"), 0.03);
  EXPECT_GT(ate_of(wrong[0], "vo.tum"), 0.03);
  CompareOptions::Clock c;
  EXPECT_TRUE(parse_reference_clock("camera", &c));
  EXPECT_EQ(c, CompareOptions::Clock::Camera);
  EXPECT_FALSE(parse_reference_clock("gps", &c));
}

}  // namespace
}  // namespace vinav::compare_clock_test
