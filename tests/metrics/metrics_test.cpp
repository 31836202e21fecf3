// ATE/RPE on synthetic trajectories: the scripts' pairing and error definitions, offsets, and failures.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <string>

#include "test_utils.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/geometry.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {
namespace {

std::vector<StampedPose> wavy_trajectory(int n, Timestamp t0, Timestamp dt) {
  std::vector<StampedPose> out;
  for (int k = 0; k < n; ++k) {
    const double s = 0.05 * k;
    out.push_back(StampedPose{t0 + k * dt, so3_exp(Vec3(0.3 * std::sin(s), 0.2 * std::cos(1.3 * s), 0.5 * s)),
                              Vec3(std::sin(s), std::cos(0.7 * s), 0.1 * s)});
  }
  return out;
}

TEST(FindClosestIndex, AsTheScripts) {
  const std::vector<double> L = {0.0, 1.0, 2.0, 3.0};
  EXPECT_EQ(find_closest_index(L, 1.5), 2);  // a tie: the first candidate the bisection met (2), not 1
  EXPECT_EQ(find_closest_index(L, -7.0), 0);
  EXPECT_EQ(find_closest_index(L, 9.0), 3);
  EXPECT_EQ(find_closest_index(L, 1.0), 1);
  EXPECT_EQ(find_closest_index(L, 2.4), 2);
  EXPECT_EQ(find_closest_index({5.0}, 1.0), 0);
}

TEST(Ate, ZeroForAnEstimateInAnotherWorldFrame) {
  const auto gt = wavy_trajectory(200, 1305031100000000000LL, 33333333);
  const Pose T(so3_exp(Vec3(0.3, -1.0, 2.0)), Vec3(4, -1, 0.5));
  std::vector<StampedPose> est;
  for (const StampedPose& g : gt) {
    const Pose e = T * to_pose(g);
    est.push_back(StampedPose{g.t + 3000000, e.q, e.p});  // 3 ms later: still associated
  }
  const AteResult r = compute_ate(gt, est, AlignMode::SE3);
  EXPECT_EQ(r.pairs(), 200);
  EXPECT_LT(r.trans.max, 1e-9);
  EXPECT_GT(compute_ate(gt, est, AlignMode::None).trans.rmse, 1.0);
  // A scaled copy: only Sim3 explains it.
  for (auto& e : est) e.p *= 0.5;
  EXPECT_LT(compute_ate(gt, est, AlignMode::Sim3).trans.max, 1e-9);
  EXPECT_NEAR(compute_ate(gt, est, AlignMode::Sim3).alignment.scale, 2.0, 1e-9);
  EXPECT_GT(compute_ate(gt, est, AlignMode::SE3).trans.rmse, 0.05);
}

TEST(Ate, OffsetAndWindow) {
  const auto gt = wavy_trajectory(100, 1000000000000LL, 100000000);  // 10 Hz
  auto est = gt;
  for (auto& e : est) e.t += 550000000;  // the estimate's clock is 0.55 s late (0.05 s off the 10 Hz grid)
  AteOptions o;
  EXPECT_THROW(compute_ate(make_tum_trajectory(gt), make_tum_trajectory(est), o), std::invalid_argument);
  o.offset_s = -0.55;
  const AteResult r = compute_ate(make_tum_trajectory(gt), make_tum_trajectory(est), o);
  EXPECT_EQ(r.pairs(), 100);
  EXPECT_LT(r.trans.max, 1e-9);
  o.max_difference_s = -1;
  EXPECT_THROW(compute_ate(make_tum_trajectory(gt), make_tum_trajectory(est), o), std::invalid_argument);
}

TEST(Ate, TooFewPairsSaysHowMany) {
  const auto gt = wavy_trajectory(100, 1000000000000LL, 100000000);
  const std::vector<StampedPose> est(gt.begin(), gt.begin() + 2);
  try {
    compute_ate(gt, est, AlignMode::SE3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 associated pairs"), std::string::npos) << e.what();
  }
  EXPECT_EQ(compute_ate(gt, est, AlignMode::PosYaw).pairs(), 2);
}

TEST(Rpe, PairingQuirkAndErrorDefinition) {
  const auto gt = wavy_trajectory(300, 1305031100000000000LL, 10000000);  // 100 Hz
  std::vector<StampedPose> est;
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int k = 0; k < 300; k += 3) {  // 33 Hz estimate with noise, in another world frame
    const Pose world(so3_exp(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3));
    const Pose e = world * to_pose(gt[k]) * Pose(so3_exp(Vec3(noise(rng), noise(rng), noise(rng))),
                                                Vec3(noise(rng), noise(rng), noise(rng)));
    est.push_back(StampedPose{gt[k].t, e.q, e.p});
  }
  const int N = static_cast<int>(est.size());
  const RpeResult r = compute_rpe(gt, est, 1.0, DeltaUnit::Frames);
  EXPECT_EQ(r.candidate_pairs, N - 2);  // (N-2, N-1) is lost to the script's j != N-1 test
  EXPECT_EQ(r.pairs(), N - 2);
  // Err = E_i⁻¹ E_j G_j⁻¹ G_i, by 4x4 matrices as the script.
  for (int k = 0; k < r.pairs(); ++k) {
    const auto [i, j] = r.pairs_est[k];
    EXPECT_EQ(j, i + 1);
    const Eigen::Matrix4d Ei = to_pose(est[i]).matrix(), Ej = to_pose(est[j]).matrix();
    const Eigen::Matrix4d Gi = to_pose(gt[3 * i]).matrix(), Gj = to_pose(gt[3 * j]).matrix();
    const Eigen::Matrix4d err = (Ej.inverse() * Ei).inverse() * (Gj.inverse() * Gi);
    EXPECT_NEAR(r.trans_errors[k], (err.block<3, 1>(0, 3).norm()), 1e-12);
    const double c = std::clamp((err.topLeftCorner<3, 3>().trace() - 1.0) / 2.0, -1.0, 1.0);
    EXPECT_NEAR(r.rot_errors_rad[k], std::acos(c), 1e-7);
  }
  EXPECT_GT(r.trans.rmse, 0.005);
  // Perfect estimate in another world frame: RPE is zero.
  std::vector<StampedPose> exact;
  for (int k = 0; k < 300; k += 3) {
    const Pose e = Pose(so3_exp(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3)) * to_pose(gt[k]);
    exact.push_back(StampedPose{gt[k].t, e.q, e.p});
  }
  const RpeResult z = compute_rpe(gt, exact, 0.3, DeltaUnit::Seconds);
  EXPECT_LT(z.trans.max, 1e-9);
  EXPECT_LT(z.rot_deg.max, 1e-5);
  for (const auto& [i, j] : z.pairs_est) EXPECT_EQ(j, i + 10);
}

TEST(Rpe, GroundtruthGapDropsPairs) {
  auto gt = wavy_trajectory(300, 1305031100000000000LL, 10000000);
  gt.erase(gt.begin() + 95, gt.begin() + 115);  // no groundtruth between 0.94 s and 1.15 s
  const auto est = wavy_trajectory(300, 1305031100000000000LL, 10000000);
  std::vector<StampedPose> est10;
  for (int k = 0; k < 300; k += 10) est10.push_back(est[k]);  // stamps 0, 0.1, ... 2.9: 1.0 s lies in the hole
  const RpeResult r = compute_rpe(gt, est10, 1.0, DeltaUnit::Frames);
  EXPECT_NEAR(r.gt_max_difference_s, 0.02, 1e-7);  // stamps as doubles near 1.3e9 s: spacing not exactly 0.01
  EXPECT_EQ(r.candidate_pairs, 28);
  // Poses at 1.0 s and 1.1 s are 0.06 s / 0.05 s from the nearest groundtruth: (9,10), (10,11), (11,12) go.
  EXPECT_EQ(r.pairs(), 25);
  for (const auto& [i, j] : r.pairs_est) EXPECT_TRUE(i < 9 || i > 11) << i;
}

TEST(Rpe, Failures) {
  const auto gt = wavy_trajectory(50, 1000000000000LL, 10000000);
  EXPECT_THROW(compute_rpe(gt, std::vector<StampedPose>{}, 1.0, DeltaUnit::Frames), std::invalid_argument);
  EXPECT_THROW(compute_rpe(gt, std::vector<StampedPose>(gt.begin(), gt.begin() + 2), 1.0, DeltaUnit::Frames),
               std::invalid_argument);  // N = 2: the only pair ends at the last pose
  EXPECT_THROW(compute_rpe(gt, gt, 1.5, DeltaUnit::Frames), std::invalid_argument);  // frames must be whole
  EXPECT_THROW(compute_rpe(gt, gt, -1.0, DeltaUnit::Seconds), std::invalid_argument);
  auto far = gt;
  for (auto& p : far) p.t += 1000000000000LL;
  EXPECT_THROW(compute_rpe(gt, far, 1.0, DeltaUnit::Frames), std::invalid_argument);
}

TEST(Report, JsonAndTable) {
  const auto gt = wavy_trajectory(100, 1000000000000LL, 100000000);
  const AteResult a = compute_ate(gt, gt);
  const nlohmann::json j = to_json(a);
  EXPECT_EQ(j["compared_pose_pairs"], 100);
  EXPECT_EQ(j["align"], "se3");
  EXPECT_EQ(j["trans_m"]["pairs"], 100);
  EXPECT_EQ(j["alignment"]["R"].size(), 3u);
  const std::string t = format_table(a);
  EXPECT_NE(t.find("ATE trans (m)"), std::string::npos) << t;
  EXPECT_NE(t.find("100"), std::string::npos) << t;
  const RpeResult r = compute_rpe(gt, gt, 2.0, DeltaUnit::Frames);
  const nlohmann::json k = to_json(r);
  EXPECT_EQ(k["delta_unit"], "f");
  EXPECT_EQ(k["compared_pose_pairs"], r.pairs());
  EXPECT_TRUE(k.contains("rot_median_as_printed_by_evaluate_rpe_rad"));
  EXPECT_NE(format_table(r).find("RPE 2 frame rot (deg)"), std::string::npos) << format_table(r);
}

TEST(Ate, OptionRulesNameTheField) {
  AteOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.max_difference_s = 0;  // > 0: the end is open
  EXPECT_EQ(test::why_invalid(o), "max_difference_s: expected a number > 0, got 0");
  o = AteOptions{};
  o.offset_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(test::why_invalid(o), "offset_s: expected a number, got inf (values must be finite)");
}

TEST(Rpe, OptionRulesNameTheField) {
  RpeOptions o;
  EXPECT_EQ(test::why_invalid(o), "");
  o.delta = 1.5;
  EXPECT_EQ(test::why_invalid(o), "delta: in frames must be an integer");
  o.unit = DeltaUnit::Seconds;  // 1.5 s is fine
  EXPECT_EQ(test::why_invalid(o), "");
  o.scale = -2;
  EXPECT_EQ(test::why_invalid(o), "scale: expected a number > 0, got -2");
}

}  // namespace
}  // namespace vinav
