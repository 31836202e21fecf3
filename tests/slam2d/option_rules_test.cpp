// The 2-D SLAM option rules: each IsValid names the field that breaks its range; members' under their key.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "test_utils.h"
#include "vinav/estimation/slam2d/ekf.h"
#include "vinav/estimation/slam2d/models.h"
#include "vinav/estimation/slam2d/montecarlo.h"
#include "vinav/estimation/slam2d/simulator.h"

namespace vinav::slam2d {
namespace {

TEST(Slam2dOptions, VehicleParamsNameTheField) {
  VehicleParams v;
  EXPECT_EQ(test::why_invalid(v), "");
  v.wheelbase = 0;
  EXPECT_EQ(test::why_invalid(v), "wheelbase: expected a number > 0, got 0");
  v = VehicleParams{};
  v.max_steer = 2.0;  // (0, pi/2)
  EXPECT_EQ(test::why_invalid(v).rfind("max_steer: expected a number in (0, 1.5707963267949", 0), 0u) << test::why_invalid(v);
}

TEST(Slam2dOptions, SimOptionsNameTheFieldAndTheVehicles) {
  SimOptions s;
  EXPECT_EQ(test::why_invalid(s), "");
  s.sigma_b = 0;  // was "noise standard deviations must be ..." for all four
  EXPECT_EQ(test::why_invalid(s), "sigma_b: expected a number > 0, got 0");
  s = SimOptions{};
  s.vehicle.dt = -1;
  EXPECT_EQ(test::why_invalid(s), "vehicle.dt: expected a number > 0, got -1");
  s = SimOptions{};
  s.loops = 0;
  EXPECT_EQ(test::why_invalid(s), "loops: expected an integer >= 1, got 0");
}

TEST(Slam2dOptions, WorldNamesTheBadPoint) {
  World w;
  EXPECT_EQ(test::why_invalid(w), "waypoints: the world has none");
  w.waypoints = {Point2(1, 2), Point2(std::numeric_limits<double>::quiet_NaN(), 0)};
  w.landmarks = {Point2(0, 0)};
  EXPECT_EQ(test::why_invalid(w), "waypoints: waypoint 1 is not finite");
}

TEST(Slam2dOptions, FilterOptionsNameTheFieldAndTheFadings) {
  FilterOptions f;
  EXPECT_EQ(test::why_invalid(f), "");
  f.gate_augment = f.gate_reject;  // >= gate_reject: equal is allowed
  EXPECT_EQ(test::why_invalid(f), "");
  f.gate_augment = f.gate_reject - 1;
  EXPECT_EQ(test::why_invalid(f), "gate_augment: must be finite and >= gate_reject");
  f = FilterOptions{};
  f.fading.rho = 2;
  EXPECT_EQ(test::why_invalid(f).rfind("fading.rho: ", 0), 0u) << test::why_invalid(f);
}

TEST(Slam2dOptions, MonteCarloOptionsNameTheField) {
  MonteCarloOptions m;
  EXPECT_EQ(test::why_invalid(m), "");
  m.trace_run = m.runs;
  EXPECT_EQ(test::why_invalid(m), "trace_run: must be < runs (or -1)");
  m = MonteCarloOptions{};
  m.window_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(test::why_invalid(m), "window_s: expected a number > 0, got inf (values must be finite)");
}

}  // namespace
}  // namespace vinav::slam2d
