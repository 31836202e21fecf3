// Control points the paper's way: fed the paper's own trajectories (Tables 5-10), the evaluator gives the averages
// that paper_tables/README.md recomputes from those tables; passes, interpolation and bad tables.
#include "vinav/eval/report/control_points.h"

#include <gtest/gtest.h>

#include "temp_files.h"
#include "test_utils.h"
#include "vinav/sensors/errors.h"

namespace vinav {
namespace {

constexpr Timestamp kSecond = 1'000'000'000;

// Knot times of a path driven at 0.25 m/s through the points (the paper: 0.2-0.3 m/s).
std::vector<Timestamp> knot_times(const std::vector<Eigen::Vector2d>& pts) {
  std::vector<Timestamp> t = {0};
  for (size_t i = 1; i < pts.size(); ++i)
    t.push_back(t.back() + static_cast<Timestamp>((pts[i] - pts[i - 1]).norm() / 0.25 * kSecond));
  return t;
}

// A piecewise-linear trajectory through pts at the knot times, sampled at `hz` and at every knot.
std::vector<StampedPose> polyline_trajectory(const std::vector<Eigen::Vector2d>& pts,
                                             const std::vector<Timestamp>& knots, double hz) {
  std::vector<StampedPose> out;
  const Timestamp step = static_cast<Timestamp>(kSecond / hz);
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    for (Timestamp t = knots[i]; t < knots[i + 1]; t += step) {
      const double u = static_cast<double>(t - knots[i]) / static_cast<double>(knots[i + 1] - knots[i]);
      StampedPose p;
      p.t = t;
      p.p.head<2>() = (1 - u) * pts[i] + u * pts[i + 1];
      out.push_back(p);
    }
  }
  StampedPose last;
  last.t = knots.back();
  last.p.head<2>() = pts.back();
  out.push_back(last);
  return out;
}

struct Recomputed {
  const char* scenario;
  Eigen::Vector2d kinect, imu_kinect;  // paper_tables/README.md, "recomputed from its own table"
};

TEST(ControlPoints, ThePapersTrajectoriesGiveThePapersRecomputedAverages) {
  const Recomputed expected[] = {{"line", {0.0553, 0.0200}, {0.0198, 0.0067}},
                                 {"ellipse", {0.4257, 0.3857}, {0.0571, 0.1143}},
                                 {"polygon", {0.0611, 0.2178}, {0.0667, 0.1518}}};
  for (const Recomputed& e : expected) {
    SCOPED_TRACE(e.scenario);
    const PaperControlPointTable paper = load_paper_control_points(test::data_path("paper_tables"), e.scenario);
    const std::vector<Timestamp> knots = knot_times(paper.truth);
    const auto truth = polyline_trajectory(paper.truth, knots, 100.0);
    // The estimates as trajectories passing the paper's estimated points when the truth passes the waypoints.
    const auto kinect = polyline_trajectory(paper.kinect, knots, 1.0);
    const auto imu_kinect = polyline_trajectory(paper.imu_kinect, knots, 100.0);
    const auto passes = find_control_point_passes(truth, paper.truth);
    ASSERT_EQ(passes.size(), paper.truth.size());
    for (size_t i = 0; i < passes.size(); ++i) {
      EXPECT_EQ(passes[i].t, knots[i]) << "waypoint " << i + 1;
      EXPECT_LT(passes[i].miss_m, 1e-9);
    }
    const ControlPointTable tk = evaluate_control_points(passes, kinect);
    const ControlPointTable ti = evaluate_control_points(passes, imu_kinect);
    EXPECT_EQ(tk.missing, 0);
    EXPECT_NEAR(tk.mean_abs_error.x(), e.kinect.x(), 5e-5);
    EXPECT_NEAR(tk.mean_abs_error.y(), e.kinect.y(), 5e-5);
    EXPECT_NEAR(ti.mean_abs_error.x(), e.imu_kinect.x(), 5e-5);
    EXPECT_NEAR(ti.mean_abs_error.y(), e.imu_kinect.y(), 5e-5);
    for (size_t i = 0; i < paper.truth.size(); ++i)
      EXPECT_NEAR((tk.rows[i].estimate - paper.kinect[i]).norm(), 0.0, 1e-9) << "waypoint " << i + 1;
    // The table form computes the same averages.
    EXPECT_NEAR((PaperControlPointTable::mean_abs_error(paper.kinect, paper.truth) - tk.mean_abs_error).norm(), 0,
                1e-12);
  }
}

TEST(ControlPoints, TheStatedAveragesThatDoNotFollowFromTheTablesAreKept) {
  // Ellipse and polygon Kinect x are the paper's two averages that its tables do not give (README).
  EXPECT_DOUBLE_EQ(paper_stated_averages("ellipse").kinect.x(), 0.55);
  EXPECT_DOUBLE_EQ(paper_stated_averages("polygon").kinect.x(), 0.11);
  EXPECT_THROW(paper_stated_averages("square"), std::invalid_argument);
}

TEST(ControlPoints, ALoopPassesItsStartTwiceAndBetweenSamples) {
  // A square loop sampled at 10 Hz whose corners fall between samples; the start is passed at t = 0 and at the end.
  const std::vector<Eigen::Vector2d> corners = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  std::vector<Timestamp> knots = {0};
  for (int i = 1; i < 5; ++i) knots.push_back(knots.back() + 4 * kSecond + 33'000'000);  // 4.033 s per side
  const auto truth = polyline_trajectory(corners, knots, 10.0);
  const auto passes = find_control_point_passes(truth, corners);
  ASSERT_EQ(passes.size(), 5u);
  EXPECT_EQ(passes.front().t, 0);
  EXPECT_EQ(passes.back().t, knots.back());
  for (size_t i = 1; i < 4; ++i) {
    EXPECT_NEAR(static_cast<double>(passes[i].t - knots[i]) / kSecond, 0.0, 0.1) << i;
    EXPECT_LT(passes[i].miss_m, 0.03) << i;  // corner cut by the 10 Hz chord
    EXPECT_TRUE(passes[i].within_radius);
  }
  // An estimate offset by (0.1, -0.05) everywhere, at about 1 Hz: interpolated at the passes (corners cut).
  std::vector<StampedPose> est;
  for (size_t k = 0; k < truth.size(); ++k)
    if (k % 10 == 0 || k + 1 == truth.size()) {
      StampedPose e = truth[k];
      e.p.head<2>() += Eigen::Vector2d(0.1, -0.05);
      est.push_back(e);
    }
  const ControlPointTable t = evaluate_control_points(passes, est);
  EXPECT_EQ(t.missing, 0);
  EXPECT_NEAR(t.mean_abs_error.x(), 0.1, 0.03);
  EXPECT_NEAR(t.mean_abs_error.y(), 0.05, 0.03);
}

TEST(ControlPoints, AWaypointNeverReachedIsFlaggedAndAShortEstimateLeavesRowsMissing) {
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {2, 0}};
  const auto truth = polyline_trajectory(line, {0, 8 * kSecond}, 10.0);
  const auto passes = find_control_point_passes(truth, {{0, 0}, {1, 1}, {2, 0}});
  ASSERT_EQ(passes.size(), 3u);
  EXPECT_FALSE(passes[1].within_radius);
  EXPECT_NEAR(passes[1].miss_m, 1.0, 1e-9);
  EXPECT_TRUE(passes[2].within_radius);
  const std::vector<StampedPose> est(truth.begin(), truth.begin() + 20);  // the first 1.9 s only
  const ControlPointTable t = evaluate_control_points(passes, est);
  EXPECT_EQ(t.missing, 2);
  EXPECT_TRUE(t.rows[0].has_estimate);
  EXPECT_THROW(find_control_point_passes({}, line), std::invalid_argument);
  EXPECT_THROW(find_control_point_passes(truth, {}), std::invalid_argument);
}

TEST(ControlPoints, ABadPaperTableNamesFileAndLine) {
  const test::TempDir tmp;
  const auto dir = tmp.path();
  tmp.write("line_control_points.csv",
            "# comment\nwaypoint,true_x,true_y,kinect_x,kinect_y,imu_kinect_x,imu_kinect_y\n1,0,0,0,0,0,0\n2,0,x,0,0,0,0\n");
  try {
    load_paper_control_points(dir, "line");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("column 5: true_y is 'x'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_paper_control_points(dir, "ellipse"), InputError);
}

}  // namespace
}  // namespace vinav
