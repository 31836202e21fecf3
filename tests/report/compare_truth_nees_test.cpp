// `vinav compare`'s NEES against the ground truth on synthetic run folders whose errors and covariances are chosen so
// that every figure is known: no alignment for a reference already in the world, the 4-DOF start gauge for a
// reference rotated in yaw and shifted (the tilt error kept), refusals and bad tables named.
#include "vinav/eval/report/compare_truth_nees.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "temp_files.h"
#include "vinav/eval/report/compare.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::truth_nees_test {  // named: the report tests build as one unity source
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr Timestamp kT0 = 100'000'000'000;  // 100 s
constexpr Timestamp kSecond = 1'000'000'000;

// The reference: constant velocity and yaw rate (so slerp and linear interpolation between its 10 Hz poses are exact).
StampedPose truth_at(Timestamp t) {
  const double s = (t - kT0) * 1e-9;
  return {t, so3_exp(Vec3(0, 0, 0.05 * s)), Vec3(0.1 * s, 0.2 * s, 0.3)};
}

std::filesystem::path write_reference(const std::filesystem::path& dir, const std::string& frame) {
  std::vector<StampedPose> poses;
  for (int k = 0; k <= 100; ++k) poses.push_back(truth_at(kT0 + k * kSecond / 10));
  const auto path = dir / "groundtruth_body.tum";
  write_tum_trajectory(path, poses, frame, "synthetic reference");
  return path;
}

TruthReference reference_of(const std::filesystem::path& path) {
  const TumTrajectory t = read_tum_trajectory(path);
  return {path.string(), t.frame, false, t.poses};
}

// P: position σ 2 cm, attitude σ 1° per axis, 1e-4 elsewhere.
Mat15 covariance() {
  Mat15 P = Mat15::Identity() * 1e-4;
  P.block<3, 3>(kDp, kDp) = Mat3::Identity() * 0.02 * 0.02;
  P.block<3, 3>(kPhi, kPhi) = Mat3::Identity() * kDeg * kDeg;
  return P;
}

// One row: the reference at t moved into the estimator's world by (yaw, shift), then off by dp (world) and tilted by
// angle tilt about the reference world's x axis (R_est = Rz(yaw)·Rx(tilt)·R_ref).
StateWithCovariance row(Timestamp t, double yaw, const Vec3& shift, const Vec3& dp, double tilt) {
  const StampedPose r = truth_at(t);
  const Quat g(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  NavState x;
  x.t = t;
  x.p = g * r.p + shift + dp;
  x.q = g * Quat(Eigen::AngleAxisd(tilt, Vec3::UnitX())) * r.q;
  x.v = Vec3(0.1, 0.2, 0);
  return {x, covariance()};
}

TEST(CompareTruthNees, KnownErrorsAgainstAReferenceInTheWorldGiveTheKnownNees) {
  const test::TempDir tmp;
  const TruthReference ref = reference_of(write_reference(tmp.path(), "imu_body"));
  // Rows between the reference's poses (1.05 s, 2.05 s, ...: interpolated), 2 cm off in x and 1° off about the
  // estimate's own z; one row after the reference ends.
  const Vec15 off = (Vec15() << 0.02, 0, 0, 0, 0, 0, 0, 0, 1.0 * kDeg, 0, 0, 0, 0, 0, 0).finished();
  std::vector<StateWithCovariance> rows;
  for (int k = 1; k <= 9; ++k) {
    StateWithCovariance r = row(kT0 + k * kSecond + kSecond / 20, 0, Vec3::Zero(), Vec3::Zero(), 0);
    r.x = r.x.boxplus(off);
    rows.push_back(r);
  }
  rows.push_back(row(kT0 + 20 * kSecond, 0, Vec3::Zero(), Vec3::Zero(), 0));
  write_state_covariance_csv(tmp.path() / "filter_covariance.csv", rows, {"synthetic filter"});

  const TruthNees n = nees_against_truth(tmp.path(), ref, TruthGauge::None, nlohmann::json(), kT0);
  ASSERT_TRUE(n.available) << n.note;
  EXPECT_EQ(n.gauge, TruthGauge::None);
  EXPECT_NE(n.gauge_text.find("no alignment"), std::string::npos) << n.gauge_text;
  ASSERT_EQ(n.estimators.size(), 1u);  // no batch table in the folder
  const EstimatorTruthNees& f = n.estimators[0];
  EXPECT_EQ(f.table, "filter_covariance.csv");
  EXPECT_EQ(f.rows, 10);
  EXPECT_EQ(f.outside, 1);
  EXPECT_EQ(f.gauge_rows, 0);
  ASSERT_EQ(f.blocks.size(), 3u);
  const double expected[3] = {2.0, 1.0, 1.0};  // (2 cm / 2 cm)² + (1° / 1°)²; each 3-D block one of them
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(f.blocks[b].used, 9) << f.blocks[b].name;
    EXPECT_NEAR(f.blocks[b].mean, expected[b], 1e-6) << f.blocks[b].name;
  }
  EXPECT_EQ(f.blocks[0].dof, 6);
  EXPECT_DOUBLE_EQ(f.blocks[0].inside, 1.0);  // 2 inside χ²(6)'s [1.24, 14.45]
  EXPECT_DOUBLE_EQ(f.blocks[1].inside, 1.0);  // 1 inside χ²(3)'s [0.22, 9.35]
  ASSERT_EQ(f.pose_series.size(), 9u);
  EXPECT_NEAR(f.pose_series.front().x(), 1.05, 1e-9);
}

TEST(CompareTruthNees, AReferenceRotatedInYawAndShiftedIsAlignedBackByTheStartAndTheTiltStays) {
  const test::TempDir tmp;
  const TruthReference ref = reference_of(write_reference(tmp.path(), "imu_body"));
  // The estimator's world: the reference's turned 30° in yaw and shifted; its attitude tilted 0.5° about the world x
  // axis at every row (a gravity direction estimated wrong: the gauge must not take it away); from the second row on
  // its position 2 cm off in y.
  const double yaw = 30 * kDeg, tilt = 0.5 * kDeg;
  const Vec3 shift(1.0, -2.0, 0.5);
  std::vector<StateWithCovariance> rows = {row(kT0, yaw, shift, Vec3::Zero(), tilt)};
  for (int k = 1; k <= 8; ++k) rows.push_back(row(kT0 + k * kSecond, yaw, shift, Vec3(0, 0.02, 0), tilt));
  write_state_covariance_csv(tmp.path() / "batch_covariance.csv", rows, {"synthetic batch"});

  // Auto: the summary says visual odometry, so the start gauge.
  const nlohmann::json summary = {{"fusion", {{"measurements", "visual odometry"}}}};
  const TruthNees n = nees_against_truth(tmp.path(), ref, TruthGauge::Auto, summary, kT0);
  ASSERT_TRUE(n.available) << n.note;
  EXPECT_EQ(n.gauge, TruthGauge::Start);
  EXPECT_NE(n.gauge_text.find("4-DOF"), std::string::npos) << n.gauge_text;
  EXPECT_NE(n.gauge_text.find("auto: visual odometry"), std::string::npos) << n.gauge_text;
  ASSERT_EQ(n.estimators.size(), 1u);
  const EstimatorTruthNees& b = n.estimators[0];
  EXPECT_EQ(b.table, "batch_covariance.csv");
  EXPECT_EQ(b.gauge_rows, 1);
  EXPECT_EQ(n.gauge_table, "batch_covariance.csv");  // no filter table here: the first one there is
  EXPECT_NEAR(n.gauge_yaw_shift[0], yaw, 1e-12);  // the Z-Y-X yaw of Rz(yaw)·Rx(tilt) is yaw exactly
  EXPECT_NEAR((n.gauge_yaw_shift.tail<3>() - shift).norm(), 0, 1e-12);
  EXPECT_EQ(b.blocks[0].used, 8);  // the first row fixed the gauge
  // Position: (2 cm / 2 cm)²; attitude: the 0.5° tilt against σ 1° per axis (an isotropic P: any axis), 0.25.
  EXPECT_NEAR(b.blocks[1].mean, 1.0, 1e-9);
  EXPECT_NEAR(b.blocks[2].mean, 0.25, 1e-9);
  EXPECT_NEAR(b.blocks[0].mean, 1.25, 1e-9);

  // Without the gauge the 30° and the metres of shift are errors: far outside the band.
  const TruthNees raw = nees_against_truth(tmp.path(), ref, TruthGauge::None, summary, kT0);
  ASSERT_TRUE(raw.available);
  EXPECT_GT(raw.estimators[0].blocks[0].mean, 1e3);
  // A filter that starts later (after a batch start): its trajectory from the run's start is in fused.tum, whose first
  // pose fixes the gauge; the filter's first row is then an estimate like any other, not left out.
  std::vector<StateWithCovariance> later(rows.begin() + 1, rows.end());
  write_state_covariance_csv(tmp.path() / "filter_covariance.csv", later, {"synthetic filter"});
  std::vector<StampedPose> fused;
  for (const auto& r : rows) fused.push_back({r.x.t, r.x.q, r.x.p - (r.x.t > kT0 ? Vec3(0, 0.02, 0) : Vec3::Zero())});
  write_tum_trajectory(tmp.path() / "fused.tum", fused, "body (IMU) B in world W", "synthetic filter");
  const TruthNees f = nees_against_truth(tmp.path(), ref, TruthGauge::Start, summary, kT0);
  ASSERT_TRUE(f.available) << f.note;
  EXPECT_EQ(f.gauge_table, "fused.tum");
  EXPECT_NEAR(f.gauge_yaw_shift[0], yaw, 1e-9);
  ASSERT_EQ(f.estimators.size(), 2u);
  EXPECT_EQ(f.estimators[0].table, "filter_covariance.csv");
  EXPECT_EQ(f.estimators[0].gauge_rows, 0);
  EXPECT_EQ(f.estimators[0].blocks[0].used, 8);
  EXPECT_NEAR(f.estimators[0].blocks[0].mean, 1.25, 1e-6);
  EXPECT_EQ(f.estimators[1].gauge_rows, 1);  // the batch's row at the start
  EXPECT_NEAR(f.estimators[1].blocks[0].mean, 1.25, 1e-6);
  std::filesystem::remove(tmp.path() / "filter_covariance.csv");
  std::filesystem::remove(tmp.path() / "fused.tum");
  // Pose fixes: auto takes no alignment.
  const nlohmann::json fixes = {{"fusion", {{"measurements", "fixes.tum"}}}};
  EXPECT_EQ(nees_against_truth(tmp.path(), ref, TruthGauge::Auto, fixes, kT0).gauge, TruthGauge::None);
}

TEST(CompareTruthNees, ACameraFrameReferenceIsRefusedAndMissingOrBadTablesAreNamed) {
  const test::TempDir tmp;
  const auto run = tmp.path() / "run";
  std::filesystem::create_directories(run);
  const TruthReference body = reference_of(write_reference(tmp.path(), "imu_body"));
  // No covariance table at all: a note naming the file vinav run writes.
  const TruthNees none = nees_against_truth(run, body, TruthGauge::None, nlohmann::json(), kT0);
  EXPECT_FALSE(none.available);
  EXPECT_NE(none.note.find("no filter_covariance.csv"), std::string::npos) << none.note;

  std::vector<StateWithCovariance> rows;
  for (int k = 1; k <= 5; ++k) rows.push_back(row(kT0 + k * kSecond, 0, Vec3::Zero(), Vec3::Zero(), 0));
  write_state_covariance_csv(run / "filter_covariance.csv", rows, {"synthetic filter"});
  // A camera-frame reference (the world's groundtruth.txt) or one of no stated frame is refused with the reason.
  for (const std::string& frame : {std::string("camera"), std::string()}) {
    TruthReference cam = body;
    cam.frame = frame;
    const TruthNees n = nees_against_truth(run, cam, TruthGauge::None, nlohmann::json(), kT0);
    EXPECT_FALSE(n.available);
    EXPECT_NE(n.note.find("the estimators' rows are the body B"), std::string::npos) << n.note;
    EXPECT_NE(n.note.find(frame.empty() ? "no '# frame:' header" : "in frame 'camera'"), std::string::npos)
        << n.note;
  }
  TruthReference csv = body;
  csv.frame.clear();
  csv.state_csv = true;  // a state CSV is the body by its format
  EXPECT_TRUE(nees_against_truth(run, csv, TruthGauge::None, nlohmann::json(), kT0).available);

  // A row with a cell missing: the file and its line.
  std::string text = test::read_file(run / "filter_covariance.csv");
  text = text.substr(0, text.rfind(',')) + "\n";
  tmp.write("run/filter_covariance.csv", text);
  try {
    nees_against_truth(run, body, TruthGauge::None, nlohmann::json(), kT0);
    FAIL() << "a short row was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("filter_covariance.csv:7"), std::string::npos) << e.what();
  }
}

TEST(CompareTruthNees, CompareTablesAndPlotsIt) {
  const test::TempDir tmp;
  const auto run = tmp.path() / "run";
  std::filesystem::create_directories(run);
  const auto gt = write_reference(tmp.path(), "imu_body");
  std::vector<StampedPose> fused;
  std::vector<StateWithCovariance> rows;
  for (int k = 0; k <= 9; ++k) {
    rows.push_back(row(kT0 + k * kSecond, 0, Vec3::Zero(), Vec3(0.02, 0, 0), 0));
    fused.push_back({rows.back().x.t, rows.back().x.q, rows.back().x.p});
  }
  write_tum_trajectory(run / "fused.tum", fused, "body (IMU) B in world W", "synthetic filter");
  write_state_covariance_csv(run / "filter_covariance.csv", rows, {"synthetic filter"});
  CompareOptions o;
  o.runs = {run};
  o.gt = gt;
  o.align = AlignMode::None;
  o.plot_dir = tmp.path();
  o.plot_prefix = "cmp";
  const auto runs = compare_runs(o);  // no summary.json: auto takes no alignment and says why
  ASSERT_TRUE(runs[0].truth_nees.available) << runs[0].truth_nees.note;
  const std::string md = compare_markdown(runs, o);
  for (const char* s : {"### NEES against the reference", "alignment: no alignment",
                        "(auto: summary.json does not say what was fused)",
                        "| filter (posterior after each epoch) | filter_covariance.csv | 10 of 10 | 1.00 |",
                        "![cmp_1_nees_truth.png](cmp_1_nees_truth.png)"})
    EXPECT_NE(md.find(s), std::string::npos) << s << "\n" << md;
  EXPECT_FALSE(cv::imread((tmp.path() / "cmp_1_nees_truth.png").string()).empty());
}

}  // namespace
}  // namespace vinav::truth_nees_test
