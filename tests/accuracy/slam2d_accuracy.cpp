// 2-D SLAM on ../shared/data/bailey_slam: the port's true path against the reference path recomputed from the
// simulator's equations (true_path_noise_free.csv), the control points' closest approaches
// (control_point_distances.csv), and a 50-run Monte-Carlo of EKF-SLAM and AFEKF-SLAM whose figures are printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "test_utils.h"
#include "vinav/eval/report/slam_report.h"

namespace vinav {
namespace {

SlamStudyData load() {
  return load_slam_study_data(test::shared_data_path("bailey_slam"), test::shared_data_path("paper_tables"));
}

TEST(Slam2dAccuracy, TruePathMatchesTheReferencePath) {
  const SlamStudyData d = load();
  const slam2d::TruePath path = slam2d::simulate_true_path(d.world, d.sim);
  std::ifstream in(test::shared_data_path("bailey_slam/true_path_noise_free.csv"));
  ASSERT_TRUE(in.good());
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "step,t,x,y,phi,G,observe");
  size_t rows = 0;
  double max_pos = 0.0, max_phi = 0.0;
  int scan_mismatch = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    int step, observe;
    double t, x, y, phi, g;
    char c;
    ASSERT_TRUE(s >> step >> c >> t >> c >> x >> c >> y >> c >> phi >> c >> g >> c >> observe) << line;
    ASSERT_LT(static_cast<size_t>(step), path.poses.size());
    max_pos = std::max(max_pos, (path.poses[step].head<2>() - Eigen::Vector2d(x, y)).norm());
    max_phi = std::max(max_phi, std::abs(slam2d::wrap_angle(path.poses[step].z() - phi)));
    scan_mismatch += (path.scan[step] != 0) != (observe != 0);
    ++rows;
  }
  EXPECT_EQ(rows, path.poses.size());  // 8780 rows: the start and 8779 steps
  EXPECT_LT(max_pos, 2e-8);            // the CSV holds 9 decimals
  EXPECT_LT(max_phi, 2e-8);
  EXPECT_EQ(scan_mismatch, 0);
  std::printf("true path: %zu poses, max |dp| %.3g m, max |dphi| %.3g rad against the reference\n", rows, max_pos,
              max_phi);
}

TEST(Slam2dAccuracy, ControlPointsClosestApproachAsTabulated) {
  const SlamStudyData d = load();
  const slam2d::TruePath path = slam2d::simulate_true_path(d.world, d.sim);
  const int steps[] = {361, 3290, 4433, 7676, 8446};
  const double dist[] = {9.5024, 3.5476, 16.7712, 16.8370, 12.1325};
  ASSERT_EQ(d.paper.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const slam2d::ClosestApproach ca = slam2d::closest_approach(path, d.paper[i].truth, 0);
    EXPECT_EQ(ca.step, steps[i]) << "point " << i + 1;
    EXPECT_NEAR(ca.distance, dist[i], 1e-4) << "point " << i + 1;
  }
}

// 50 runs of each filter over one pass, gated nearest-neighbour association as the simulator's default.
// The figures are printed (they go in the README); the assertions guard against regressions of the port.
TEST(Slam2dAccuracy, MonteCarloFiftyRuns) {
  const SlamStudyData d = load();
  slam2d::MonteCarloOptions mc;
  mc.runs = 50;
  mc.seed = 1;
  mc.trace_run = -1;
  for (const auto& p : d.paper) mc.control_points.push_back(p.truth);
  struct Case {
    const char* name;
    FadingOptions::Mode mode;
    slam2d::FadeBlocks blocks;
  };
  for (const Case& c : {Case{"ekf", FadingOptions::Mode::Off, slam2d::FadeBlocks::Whole},
                        Case{"afekf-vehicle", FadingOptions::Mode::Single, slam2d::FadeBlocks::Vehicle},
                        Case{"afekf-vblock", FadingOptions::Mode::Single, slam2d::FadeBlocks::VehicleBlock},
                        Case{"afekf-whole", FadingOptions::Mode::Single, slam2d::FadeBlocks::Whole}}) {
    slam2d::FilterOptions f = d.filter;
    f.fading.mode = c.mode;
    f.fade_blocks = c.blocks;
    const slam2d::MonteCarloResult r = slam2d::run_monte_carlo(d.world, d.sim, f, mc);
    Eigen::Vector2d cp_abs = Eigen::Vector2d::Zero();
    for (const auto& cp : r.control_points) cp_abs += cp.mean_abs_error / 5.0;
    std::printf("%-14s failed %d/50, time-RMS pos %.3f m, heading %.3f deg, landmark RMSE %.3f m, mean NEES %.2f "
                "(bounds %.2f..%.2f, %.0f %% above), CP mean |e| %.2f / %.2f m, wrong assoc %ld of %ld, %.2f s\n",
                c.name, r.failed_runs, r.time_rmse_pos, r.time_rmse_phi * 180 / 3.14159265358979, r.landmark_rmse,
                r.overall.mean_nees, r.nees_lower, r.nees_upper, 100 * r.overall.fraction_above, cp_abs.x(),
                cp_abs.y(), r.association.wrong, r.association.associated, r.wall_s);
    // Plain EKF-SLAM is over-confident on this simulator (the literature's finding): the 50-run NEES averaged over
    // the pass lies above the upper 95 % bound.
    if (c.mode == FadingOptions::Mode::Off) {
      EXPECT_GT(r.overall.mean_nees, r.nees_upper);
    }
    if (c.blocks != slam2d::FadeBlocks::Whole || c.mode == FadingOptions::Mode::Off) {
      EXPECT_EQ(r.failed_runs, 0) << c.name;
      // Measured 6.64 m / 6.71 m (issue 8 note); a regression guard, not a goal.
      EXPECT_LT(r.time_rmse_pos, 7.5) << c.name;
      EXPECT_LT(r.landmark_rmse, 7.5) << c.name;
      EXPECT_LT(static_cast<double>(r.association.wrong), 0.01 * r.association.associated) << c.name;
    }
  }
}

}  // namespace
}  // namespace vinav
