// The simulated polygon end to end (the experiment's sim job: render, VO, fusion, control points), one whole pass
// of the paper's path at 1 Hz: IMU/Kinect (EKF, relative coupling, the default) near the truth at the control
// points and not worse than Kinect only, there and in ATE. Measured (seed 1, control points 2-9, the ones both
// have: the relative filter starts at the first visual motion, t = 1 s): Kinect only 2.75 cm, IMU/Kinect EKF
// relative 0.43 cm (1.69 from the levelled guess, before the batch start); ATE 2.09 / 0.59 cm; the absolute EKF
// 4.13 cm (README "The paper's experiment, reproduced").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "temp_files.h"
#include "vinav/eval/report/experiment_paper.h"

namespace vinav {
namespace {

const nlohmann::json& estimator(const nlohmann::json& r, const char* name) {
  const nlohmann::json& e = r["frontends"]["default"]["estimators"][name];
  EXPECT_TRUE(e.value("ok", false)) << name << ": " << e.value("error", std::string());
  return e;
}

// Mean distance to the truth over the control points where both estimators have an estimate.
void common_mean_distance(const nlohmann::json& a, const nlohmann::json& b, double* mean_a, double* mean_b) {
  double sa = 0, sb = 0;
  int n = 0;
  for (size_t i = 0; i < a["control"].size() && i < b["control"].size(); ++i) {
    const nlohmann::json& ra = a["control"][i];
    const nlohmann::json& rb = b["control"][i];
    if (!ra["has_estimate"].get<bool>() || !rb["has_estimate"].get<bool>()) continue;
    auto dist = [](const nlohmann::json& row) {
      return std::hypot(row["estimate"][0].get<double>() - row["true"][0].get<double>(),
                        row["estimate"][1].get<double>() - row["true"][1].get<double>());
    };
    sa += dist(ra), sb += dist(rb), ++n;
  }
  ASSERT_GE(n, 7) << "control points with both estimates";
  *mean_a = sa / n;
  *mean_b = sb / n;
}

TEST(ExperimentPolygon, ImuKinectIsNearTheControlPointsAndNotWorseThanKinectOnly) {
  const test::TempDir tmp;
  ExperimentJob job{"sim-polygon-s1", "sim", "polygon", 1, 1};
  JobContext ctx;
  ctx.dir = tmp.path();
  ctx.settings.frontends = {"default"};
  const nlohmann::json r = run_sim_job(job, ctx);
  ASSERT_EQ(r["passes"].size(), 9u) << "the paper's polygon: 9 control points";
  EXPECT_EQ(r["frontends"]["default"]["vo"]["failed"].get<int>(), 0);
  const nlohmann::json& kinect = estimator(r, "kinect");
  const nlohmann::json& fused = estimator(r, "ekf_relative");
  const nlohmann::json& fused_abs = estimator(r, "ekf_absolute");
  EXPECT_LE(fused.value("missing", 99), 1) << "the relative filter misses the start point only";
  double kinect_cp = 0, fused_cp = 0;
  common_mean_distance(kinect, fused, &kinect_cp, &fused_cp);
  const double kinect_ate = kinect["ate_m"].get<double>(), fused_ate = fused["ate_m"].get<double>();
  std::printf("polygon s1, control points 2-9: mean distance Kinect only %.4f m, IMU/Kinect EKF relative %.4f m "
              "(absolute %.4f m over 1-9); ATE %.4f / %.4f m\n",
              kinect_cp, fused_cp, fused_abs.value("mean_dist_m", 1e9), kinect_ate, fused_ate);
  EXPECT_LT(fused_cp, 0.01) << "IMU/Kinect farther than 1 cm from the control points (measured 0.43 cm)";
  EXPECT_LE(fused_cp, kinect_cp) << "IMU/Kinect worse than Kinect only at the control points (measured 0.43 / 2.75)";
  EXPECT_LE(fused_ate, kinect_ate) << "IMU/Kinect ATE above Kinect only's (measured 0.59 / 2.09 cm)";
  EXPECT_LT(kinect_cp, 0.05) << "Kinect only farther than 5 cm (measured 2.75 cm)";
  EXPECT_LT(fused_abs.value("mean_dist_m", 1e9), 0.10) << "IMU/Kinect EKF absolute farther than 10 cm (measured 4.13 cm)";
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "world")) << "the rendered world is removed after the job";
}

}  // namespace
}  // namespace vinav
