// A short simulated polygon end to end (the experiment's sim job: render, VO, fusion, control points): IMU/Kinect
// within a stated bound of the truth at the control points it passes. Measured with the fusion as it is (mean
// distance over control points 1-3): Kinect only 3.8 mm, IMU/Kinect EKF relative 12.5 mm, absolute 160 mm — the
// fused estimate is NOT yet better than Kinect only; the bounds below hold that state, the fusion issue tightens it.
#include <gtest/gtest.h>

#include <cstdio>

#include "temp_files.h"
#include "vinav/eval/report/experiment_paper.h"

namespace vinav {
namespace {

double mean_distance(const nlohmann::json& r, const char* estimator, int max_missing) {
  const nlohmann::json& e = r["frontends"]["default"]["estimators"][estimator];
  EXPECT_TRUE(e.value("ok", false)) << estimator << ": " << e.value("error", std::string());
  EXPECT_LE(e.value("missing", 99), max_missing) << estimator;
  return e.value("mean_dist_m", 1e9);
}

TEST(ExperimentPolygon, ImuKinectIsNearTheControlPoints) {
  const test::TempDir tmp;
  ExperimentJob job{"sim-polygon-s1", "sim", "polygon", 1, 1};
  JobContext ctx;
  ctx.dir = tmp.path();
  ctx.settings.frontends = {"default"};
  ctx.settings.sim_duration_s = 20.0;  // waypoints 1-3 of Table 9 (0,0) -> (2.5,0) -> (3.7,1), 21 frames at 1 Hz
  const nlohmann::json r = run_sim_job(job, ctx);
  ASSERT_EQ(r["passes"].size(), 3u);
  EXPECT_EQ(r["frontends"]["default"]["vo"]["failed"].get<int>(), 0);
  const double kinect = mean_distance(r, "kinect", 0);
  // The relative filter starts at its first visual motion (t = 1 s): the start point has no estimate.
  const double fused = mean_distance(r, "ekf_relative", 1);
  const double fused_abs = mean_distance(r, "ekf_absolute", 0);
  std::printf("short polygon, control points 1-3: mean distance Kinect only %.4f m, IMU/Kinect EKF relative %.4f m, "
              "absolute %.4f m\n", kinect, fused, fused_abs);
  EXPECT_LT(kinect, 0.02) << "Kinect only farther than 2 cm from the control points (measured 3.8 mm)";
  EXPECT_LT(fused, 0.05) << "IMU/Kinect (EKF, relative) farther than 5 cm from the control points (measured 12.5 mm)";
  EXPECT_LT(fused_abs, 0.30) << "IMU/Kinect (EKF, absolute) farther than 30 cm (measured 16.0 cm)";
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "world")) << "the rendered world is removed after the job";
}

}  // namespace
}  // namespace vinav
