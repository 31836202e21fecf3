// `vinav compare`'s bias errors on a synthetic run folder with known offsets: the filter's gyro bias 2 mrad/s and its
// accel bias 0.01 m/s² off the reference, the batch's exact; references as imu_biases.csv and as a state CSV.
#include "vinav/eval/report/compare_biases.h"

#include <gtest/gtest.h>

#include <fstream>

#include "temp_files.h"
#include "vinav/eval/report/compare.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

constexpr Timestamp kBiasT0 = 100'000'000'000;  // 100 s

// Biases linear in time (so linear interpolation between reference rows is exact).
Vec3 true_bg(Timestamp t) { return Vec3(0.01, -0.02, 0.005) + 1e-4 * (t - kBiasT0) * 1e-9 * Vec3(1, 2, -1); }
Vec3 true_ba(Timestamp t) { return Vec3(0.1, 0.05, -0.08) - 1e-3 * (t - kBiasT0) * 1e-9 * Vec3(1, 0, 1); }

void write_bias_run(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<StampedPose> fused;
  std::vector<StateWithCovariance> f, b;
  for (int k = 0; k <= 10; ++k) {
    NavState x;
    x.t = kBiasT0 + k * 1'000'000'000LL + 3'000'000;  // between the reference's rows
    x.bg = true_bg(x.t);
    x.ba = true_ba(x.t);
    fused.push_back({x.t, x.q, x.p});
    b.push_back({x, Mat15::Identity() * 1e-4});
    x.bg += Vec3(0.002, 0, 0);
    x.ba += Vec3(0, 0, 0.01);
    f.push_back({x, Mat15::Identity() * 1e-4});
  }
  write_tum_trajectory(dir / "fused.tum", fused, "body (IMU) B in world W", "synthetic filter");
  write_state_covariance_csv(dir / "filter_covariance.csv", f, {"synthetic filter"});
  write_state_covariance_csv(dir / "batch_covariance.csv", b, {"synthetic batch"});
}

// imu_biases.csv as `vinav simulate world` writes it (100 Hz), and the same biases as a 17-column state CSV (10 Hz).
void write_references(const std::filesystem::path& dir) {
  std::ofstream sim(dir / "imu_biases.csv"), state(dir / "state.csv");
  sim << "#timestamp [ns],bg_x [rad s^-1],bg_y,bg_z,ba_x [m s^-2],ba_y,ba_z\n";
  state << "#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,bw_x,bw_y,bw_z,ba_x,ba_y,ba_z\n";
  sim.precision(12);
  state.precision(12);
  for (int k = 0; k <= 1100; ++k) {
    const Timestamp t = kBiasT0 + k * 10'000'000LL;
    const Vec3 g = true_bg(t), a = true_ba(t);
    sim << t << "," << g.x() << "," << g.y() << "," << g.z() << "," << a.x() << "," << a.y() << "," << a.z() << "\n";
    if (k % 10 == 0)
      state << t << ",0,0,0,1,0,0,0,0,0,0," << g.x() << "," << g.y() << "," << g.z() << "," << a.x() << "," << a.y()
            << "," << a.z() << "\n";
  }
}

TEST(CompareBiases, KnownOffsetsAgainstBothReferenceFormats) {
  const test::TempDir tmp;
  write_bias_run(tmp.path() / "run");
  write_references(tmp.path());
  for (const char* ref : {"imu_biases.csv", "state.csv"}) {
    const auto r = compare_biases(tmp.path() / "run", read_bias_reference(tmp.path() / ref));
    ASSERT_EQ(r.size(), 2u) << ref;
    EXPECT_EQ(r[0].source, "filter_covariance.csv");
    EXPECT_EQ(r[0].epochs, 11);
    EXPECT_NEAR(r[0].gyro_rmse, 0.002, 1e-9) << ref;
    EXPECT_NEAR(r[0].accel_rmse, 0.01, 1e-9) << ref;
    EXPECT_NEAR(r[0].gyro_axis_rmse.x(), 0.002, 1e-9);
    EXPECT_NEAR(r[0].gyro_axis_rmse.y(), 0.0, 1e-9);
    EXPECT_NEAR(r[0].accel_axis_rmse.z(), 0.01, 1e-9);
    EXPECT_EQ(r[1].source, "batch_covariance.csv");
    EXPECT_NEAR(r[1].gyro_rmse, 0.0, 1e-9) << ref;
    EXPECT_NEAR(r[1].accel_rmse, 0.0, 1e-9) << ref;
  }
}

TEST(CompareBiases, CompareReportsThemPerRunAndInTheStudyTable) {
  const test::TempDir tmp;
  write_bias_run(tmp.path() / "a");
  write_bias_run(tmp.path() / "b");
  write_references(tmp.path());
  CompareOptions o;
  o.runs = {tmp.path() / "a", tmp.path() / "b"};
  o.gt = tmp.path() / "state.csv";  // a state CSV as --gt carries the biases too
  const auto runs = compare_runs(o);
  ASSERT_EQ(runs.size(), 2u);
  ASSERT_EQ(runs[0].biases.size(), 2u);
  EXPECT_NEAR(runs[0].biases[0].gyro_rmse, 0.002, 1e-9);
  const std::string md = compare_markdown(runs, o);
  EXPECT_NE(md.find("| filter (posterior at its epochs) | 11 | 2.000 | 2.000 / 0.000 / 0.000 | 0.0100 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("filter (posterior at its epochs): bias RMSE gyro (mrad/s) / accel (m/s²) |"), std::string::npos);
  EXPECT_NE(md.find(" 2.000 / 0.0100 | 0.000 / 0.0000 |"), std::string::npos) << md;
  // A TUM --gt without --gt-biases: no bias table.
  o.gt = tmp.path() / "a" / "fused.tum";
  EXPECT_TRUE(compare_runs(o)[0].bias_reference.empty());
}

TEST(CompareBiases, BadReferencesAreNamed) {
  const test::TempDir tmp;
  const auto bad = tmp.path() / "imu_biases.csv";
  std::ofstream(bad) << "#timestamp [ns],bgx,bgy,bgz,bax,bay,baz\n1000,0,0,0,0,0,0\n2000,0,0,x,0,0,0\n";
  try {
    read_bias_reference(bad);
    FAIL() << "a malformed row was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("imu_biases.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_bias_reference(tmp.path() / "missing.csv"), InputError);
  const auto empty = tmp.path() / "empty.csv";
  std::ofstream(empty) << "# nothing\n";
  EXPECT_THROW(read_bias_reference(empty), InputError);
}

}  // namespace
}  // namespace vinav
