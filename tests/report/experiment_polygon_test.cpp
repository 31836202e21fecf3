// A short simulated polygon end to end (the experiment's sim job: render, VO, fusion, control points): IMU/Kinect
// within a stated bound of the truth at the control points it passes, and not worse than Kinect only.
#include <gtest/gtest.h>

#include <cstdio>

#include "temp_files.h"
#include "vinav/eval/report/experiment_paper.h"

namespace vinav {
namespace {

double mean_distance(const nlohmann::json& r, const char* estimator) {
  const nlohmann::json& e = r["frontends"]["default"]["estimators"][estimator];
  EXPECT_TRUE(e.value("ok", false)) << estimator << ": " << e.value("error", std::string());
  EXPECT_EQ(e.value("missing", -1), 0) << estimator;
  return e.value("mean_dist_m", 1e9);
}

TEST(ExperimentPolygon, ImuKinectIsNearTheControlPointsAndNotWorseThanKinectOnly) {
  const test::TempDir tmp;
  ExperimentJob job{"sim-polygon-s1", "sim", "polygon", 1, 1};
  JobContext ctx;
  ctx.dir = tmp.path();
  ctx.settings.frontends = {"default"};
  ctx.settings.sim_duration_s = 20.0;  // waypoints 1-3 of Table 9 (0,0) -> (2.5,0) -> (3.7,1), 21 frames at 1 Hz
  const nlohmann::json r = run_sim_job(job, ctx);
  ASSERT_EQ(r["passes"].size(), 3u);
  EXPECT_EQ(r["frontends"]["default"]["vo"]["failed"].get<int>(), 0);
  const double kinect = mean_distance(r, "kinect");
  const double fused = mean_distance(r, "ekf_relative");
  const double fused_abs = mean_distance(r, "ekf_absolute");
  std::printf("short polygon, control points 1-3: mean distance Kinect only %.4f m, IMU/Kinect EKF relative %.4f m, "
              "absolute %.4f m\n", kinect, fused, fused_abs);
  EXPECT_LT(fused, 0.05) << "IMU/Kinect (EKF, relative coupling) farther than 5 cm from the control points";
  EXPECT_LE(fused, kinect + 0.005) << "IMU/Kinect worse than Kinect only at the control points";
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "world")) << "the rendered world is removed after the job";
}

}  // namespace
}  // namespace vinav
