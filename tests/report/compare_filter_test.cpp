// `vinav compare`'s filter-against-batch part on a short synthetic run folder whose differences and covariances are
// chosen so that every figure is known: the filter 2 cm and 1° off the batch, P_f − P_s = (2 cm)², (1°)² per axis.
#include "vinav/eval/report/compare_filter.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "temp_files.h"
#include "vinav/eval/report/compare.h"
#include "vinav/estimation/chi2.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr Timestamp kT0 = 100'000'000'000;  // 100 s

NavState batch_state(Timestamp t) {
  NavState x;
  x.t = t;
  const double s = (t - kT0) * 1e-9;
  x.p = Vec3(0.1 * s, 0.05 * s * s, 0.0);
  x.q = so3_exp(Vec3(0, 0, 0.05 * s));
  x.v = Vec3(0.1, 0.1 * s, 0);
  return x;
}

// The filter's state: the batch's moved by 2 cm along x and 1° about its own z (the vinav error state).
const Vec15 kOffset = (Vec15() << 0.02, 0, 0, 0, 0, 0, 0, 0, 1.0 * kDeg, 0, 0, 0, 0, 0, 0).finished();

// A run folder: fused.tum and batch.tum at 10 Hz over 10 s, epochs every second from 101 s to 109 s, the last one
// with P_f = P_s (nothing learnt after it: left out); the batch also at the start keyframe, 100 s.
void write_run(const std::filesystem::path& dir) {
  std::vector<StampedPose> fused, batch;
  for (int k = 0; k <= 100; ++k) {
    const NavState xs = batch_state(kT0 + k * 100'000'000LL), xf = xs.boxplus(kOffset);
    batch.push_back({xs.t, xs.q, xs.p});
    fused.push_back({xf.t, xf.q, xf.p});
  }
  write_tum_trajectory(dir / "batch.tum", batch, "body (IMU) B in world W", "synthetic batch");
  write_tum_trajectory(dir / "fused.tum", fused, "body (IMU) B in world W", "synthetic filter");
  Mat15 Ps = Mat15::Identity() * 1e-4, C = Mat15::Identity() * 1e-5;
  C.block<3, 3>(0, 0) = Mat3::Identity() * 0.02 * 0.02;
  C.block<3, 3>(6, 6) = Mat3::Identity() * kDeg * kDeg;
  std::vector<StateWithCovariance> f, b = {{batch_state(kT0), Ps}};
  for (int s = 1; s <= 9; ++s) {
    const NavState xs = batch_state(kT0 + s * 1'000'000'000LL);
    b.push_back({xs, Ps});
    f.push_back({xs.boxplus(kOffset), s < 9 ? Mat15(Ps + C) : Ps});
  }
  write_state_covariance_csv(dir / "filter_covariance.csv", f, {"synthetic filter"});
  write_state_covariance_csv(dir / "batch_covariance.csv", b, {"synthetic batch"});
}

TEST(CompareFilter, DifferencesAndNeesOfAKnownFolder) {
  const test::TempDir tmp;
  const auto run = tmp.path() / "run";
  std::filesystem::create_directories(run);
  write_run(run);

  const auto d = filter_differences(run, kT0);
  ASSERT_EQ(d.size(), 1u);  // no window_lag.tum
  EXPECT_EQ(d[0].smoother, "batch.tum");
  EXPECT_EQ(d[0].samples, 101);
  EXPECT_NEAR(d[0].pos_rmse, 0.02, 1e-6);
  EXPECT_NEAR(d[0].att_rmse_deg, 1.0, 1e-4);
  ASSERT_EQ(d[0].series.size(), 101u);
  EXPECT_NEAR(d[0].series.back().x(), 10.0, 1e-9);

  const FilterNees n = filter_nees_against_batch(run, kT0);
  ASSERT_TRUE(n.available) << n.note;
  EXPECT_EQ(n.matched, 9);
  EXPECT_EQ(n.used, 8);
  EXPECT_NE(n.note.find("1 of 9 epochs left out"), std::string::npos) << n.note;
  ASSERT_EQ(n.blocks.size(), 4u);
  // e = (2 cm, 1°) against σ = (2 cm, 1°): 1 per 3-D block, 2 for the pose and the full state (v, biases agree).
  const double expected[4] = {2.0, 1.0, 1.0, 2.0};
  for (int b = 0; b < 4; ++b) {
    EXPECT_EQ(n.blocks[b].used, 8) << n.blocks[b].name;
    EXPECT_NEAR(n.blocks[b].mean, expected[b], 1e-4) << n.blocks[b].name;
  }
  EXPECT_EQ(n.blocks[0].dof, 6);
  EXPECT_NEAR(n.blocks[0].lo, 1.2373, 1e-3);  // χ²(6) 2.5 % and 97.5 %
  EXPECT_NEAR(n.blocks[0].hi, 14.449, 1e-3);
  EXPECT_DOUBLE_EQ(n.blocks[0].inside, 1.0);   // 2 is inside [1.24, 14.45]
  EXPECT_DOUBLE_EQ(n.blocks[3].inside, 0.0);   // 2 is below χ²(15)'s 6.26: too small a difference
  EXPECT_LT(n.blocks[0].mean_hi, n.blocks[0].hi);  // the mean's band is narrower

  // Through compare_runs: the tables in the Markdown and the three plots beside it.
  CompareOptions o;
  o.runs = {run};
  o.align = AlignMode::None;
  o.plot_dir = tmp.path();
  o.plot_prefix = "cmp";
  const auto runs = compare_runs(o);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].plots.size(), 3u);
  for (const char* png : {"cmp_1_trajectories.png", "cmp_1_error.png", "cmp_1_filter_vs_batch.png"})
    EXPECT_FALSE(cv::imread((tmp.path() / png).string()).empty()) << png;
  const std::string md = compare_markdown(runs, o);
  for (const char* s : {"| batch.tum | 101 | 0.0200 |", "| pose [dp, dtheta] | 6 | 8 | 2.00 |",
                        "![cmp_1_filter_vs_batch.png](cmp_1_filter_vs_batch.png)"})
    EXPECT_NE(md.find(s), std::string::npos) << s << "\n" << md;
  EXPECT_EQ(runs[0].nees.batch_table, "batch_covariance.csv");

  // A batch over the filter's own data, when the folder has one, is the table the NEES takes (here the batch's
  // covariance halved: P_f − P_s grows by P_s / 2, so the last epoch, P_f = P_s before, is no longer left out).
  auto rows = read_state_covariance_csv(run / "batch_covariance.csv");
  for (auto& r : rows) r.P *= 0.5;
  write_state_covariance_csv(run / "batch_filter_data_covariance.csv", rows, {"same data"});
  const FilterNees same = filter_nees_against_batch(run, kT0);
  ASSERT_TRUE(same.available) << same.note;
  EXPECT_EQ(same.batch_table, "batch_filter_data_covariance.csv");
  EXPECT_EQ(same.used, 9);
  // Epochs 1-8: (2 cm)² / ((2 cm)² + P_s/2) + (1°)² / ((1°)² + P_s/2); epoch 9: (2 cm)² / (P_s/2) + (1°)² / (P_s/2).
  const double h = 0.5e-4, d2 = kDeg * kDeg;
  const double expected_mean = (8 * (4e-4 / (4e-4 + h) + d2 / (d2 + h)) + (4e-4 / h + d2 / h)) / 9;
  EXPECT_NEAR(same.blocks[0].mean, expected_mean, 1e-3 * expected_mean);
}

// A folder where the later data taught the filter nothing about its heading (P_f − P_s zero in dθ_z) while the two
// disagree there by 5° (a linearisation difference, not in C): the full-block NEES leaves every epoch out of the pose,
// the informed-subspace NEES keeps the other five pose directions at every epoch and names the one it dropped.
TEST(CompareFilter, InformedSubspaceNeesUsesEveryEpochAndNamesTheDroppedDirections) {
  const test::TempDir tmp;
  const Vec15 off = (Vec15() << 0.02, 0, 0, 0, 0, 0, 1.0 * kDeg, 0, 5.0 * kDeg, 0, 0, 0, 0, 0, 0).finished();
  Mat15 Ps = Mat15::Identity() * 1e-4, C = Mat15::Identity() * 1e-5;
  C.block<3, 3>(0, 0) = Mat3::Identity() * 0.02 * 0.02;
  C(6, 6) = C(7, 7) = kDeg * kDeg;
  C(8, 8) = 0;
  std::vector<StateWithCovariance> f, b;
  for (int s = 1; s <= 6; ++s) {
    const NavState xs = batch_state(kT0 + s * 1'000'000'000LL);
    b.push_back({xs, Ps});
    f.push_back({xs.boxplus(off), Mat15(Ps + C)});
  }
  write_state_covariance_csv(tmp.path() / "filter_covariance.csv", f, {"synthetic filter"});
  write_state_covariance_csv(tmp.path() / "batch_covariance.csv", b, {"synthetic batch"});
  const FilterNees n = filter_nees_against_batch(tmp.path(), kT0);
  ASSERT_TRUE(n.available) << n.note;
  EXPECT_EQ(n.used, 0);  // every epoch has a direction of the pose with no share
  EXPECT_EQ(n.blocks[1].used, 6);  // position alone is well conditioned
  ASSERT_EQ(n.subspace.size(), 4u);
  const SubspaceNees& pose = n.subspace[0];
  EXPECT_EQ(pose.epochs, 6);
  EXPECT_EQ(pose.dof_kept, 30);  // 5 of 6 directions at each epoch
  // Kept: (2 cm)² / (2 cm)² + (1°)² / (1°)² = 2 over 5 directions; the 5° in dθ_z is not counted.
  EXPECT_NEAR(pose.per_dof, 0.4, 1e-6);
  ASSERT_EQ(pose.dropped.size(), 1u);
  EXPECT_EQ(pose.dropped[0].first, "dtheta_z");
  EXPECT_EQ(pose.dropped[0].second, 6);
  EXPECT_NEAR(pose.per_dof_lo, chi2_quantile(0.025, 30) / 30, 1e-9);
  EXPECT_DOUBLE_EQ(pose.inside, 1.0);  // 2 is inside χ²(5)'s [0.83, 12.83]
  const SubspaceNees& full = n.subspace[3];
  EXPECT_EQ(full.dof_kept, 6 * 14);
  EXPECT_NEAR(full.per_dof, 2.0 / 14, 1e-6);
  // The Markdown says what was dropped.
  CompareOptions o;
  o.runs = {tmp.path()};
  std::vector<StampedPose> traj;
  for (const auto& r : f) traj.push_back({r.x.t, r.x.q, r.x.p});
  write_tum_trajectory(tmp.path() / "fused.tum", traj, "body (IMU) B in world W", "synthetic filter");
  traj.clear();
  for (const auto& r : b) traj.push_back({r.x.t, r.x.q, r.x.p});
  write_tum_trajectory(tmp.path() / "batch.tum", traj, "body (IMU) B in world W", "synthetic batch");
  const std::string md = compare_markdown(compare_runs(o), o);
  EXPECT_NE(md.find("| pose [dp, dtheta] | 6 | 6 | 5.00 | 0.40 |"), std::string::npos) << md;
  EXPECT_NE(md.find("dtheta_z 6 |"), std::string::npos) << md;
}

TEST(CompareFilter, SaysWhenTheFilterAndTheBatchWeighedTheDataDifferently) {
  auto summary = [](int rejected, int weighted, const nlohmann::json& huber) {
    nlohmann::json s = {{"fusion", {{"counts", {{"epochs", 74}, {"rejected", rejected}, {"huber_weighted", weighted}}},
                                    {"graph", nlohmann::json::object()}}}};
    if (!huber.is_null()) s["fusion"]["graph"]["huber_probability"] = huber;
    return s;
  };
  // Every epoch applied as is and no loss in the graph: the same data, nothing to say.
  EXPECT_EQ(robust_data_note(summary(0, 0, 0.0)), "");
  EXPECT_EQ(robust_data_note(nlohmann::json::object()), "");
  const std::string both = robust_data_note(summary(1, 6, 0.99));
  EXPECT_NE(both.find("rejected 1 and down-weighted 6 of its 74 epochs"), std::string::npos) << both;
  EXPECT_NE(both.find("own Huber loss on its residuals (p = 0.99)"), std::string::npos) << both;
  // The graph's loss alone differs from a filter that applied every epoch as is.
  EXPECT_NE(robust_data_note(summary(0, 0, 0.95)).find("p = 0.95"), std::string::npos);
  EXPECT_NE(robust_data_note(summary(0, 2, 0.0)).find("as they are (no robust loss)"), std::string::npos);
  EXPECT_NE(robust_data_note(summary(2, 0, nullptr)).find("its own robust loss, if any"), std::string::npos);
}

TEST(CompareFilter, MissingOrBadTablesAreNamed) {
  const test::TempDir tmp;
  write_run(tmp.path());
  std::filesystem::remove(tmp.path() / "batch_covariance.csv");
  const FilterNees none = filter_nees_against_batch(tmp.path(), kT0);
  EXPECT_FALSE(none.available);
  EXPECT_NE(none.note.find("batch_covariance.csv"), std::string::npos) << none.note;
  // A row with a cell missing: the file and its line.
  std::string text = test::read_file(tmp.path() / "filter_covariance.csv");
  text = text.substr(0, text.rfind(',')) + "\n";
  tmp.write("batch_covariance.csv", text);
  try {
    filter_nees_against_batch(tmp.path(), kT0);
    FAIL() << "a short row was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("batch_covariance.csv:11"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vinav
