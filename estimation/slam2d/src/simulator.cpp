// 2-D SLAM world simulator: waypoint steering of the true vehicle, noisy controls, noisy range-bearing scans.
#include "vinav/estimation/slam2d/simulator.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "vinav/sensors/field_check.h"

namespace vinav::slam2d {

namespace {

std::mt19937 make_stream(std::uint64_t seed, std::uint32_t stream) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed & 0xffffffffu), static_cast<std::uint32_t>(seed >> 32), stream};
  return std::mt19937(seq);
}

/// Index of the first point with a non-finite coordinate, -1 when every point is finite.
int first_non_finite(const std::vector<Point2>& points) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) return static_cast<int>(i);
  return -1;
}

}  // namespace

bool World::IsValid(std::string* error) const {
  const int landmark = first_non_finite(landmarks), waypoint = first_non_finite(waypoints);
  return FieldCheck(error)
      .rule("waypoints", !waypoints.empty(), "the world has none")
      .rule("landmarks", landmark < 0, "landmark " + std::to_string(landmark) + " is not finite")
      .rule("waypoints", waypoint < 0, "waypoint " + std::to_string(waypoint) + " is not finite")
      .ok();
}

bool SimOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .member("vehicle", vehicle)
      .number("max_range", max_range, Bounds::positive())
      .number("dt_observe", dt_observe, Bounds::positive())
      .number("sigma_v", sigma_v, Bounds::positive())
      .number("sigma_g", sigma_g, Bounds::positive())
      .number("sigma_r", sigma_r, Bounds::positive())
      .number("sigma_b", sigma_b, Bounds::positive())
      .integer("loops", loops, 1)
      .ok();
}

Eigen::Matrix2d SimOptions::Q() const { return Eigen::Vector2d(sigma_v * sigma_v, sigma_g * sigma_g).asDiagonal(); }
Eigen::Matrix2d SimOptions::R() const { return Eigen::Vector2d(sigma_r * sigma_r, sigma_b * sigma_b).asDiagonal(); }

Simulator::Simulator(World world, SimOptions options, std::uint64_t seed)
    : world_(std::move(world)),
      options_(options),
      steering_(options.vehicle, options.loops),
      control_rng_(make_stream(seed, 1)),
      sensor_rng_(make_stream(seed, 2)) {
  std::string error;
  if (!world_.IsValid(&error)) throw std::invalid_argument("slam2d::Simulator: " + error);
  if (!options_.IsValid(&error)) throw std::invalid_argument("slam2d::Simulator: " + error);
}

bool Simulator::next(SimStep* out) {
  if (done_) return false;
  const VehicleParams& vp = options_.vehicle;
  const int loop_before = steering_.loop();
  if (!steering_.step(x_true_, world_.waypoints)) done_ = true;  // this is the last step
  const double g = steering_.steering();
  x_true_ = predict_vehicle(x_true_, vp.speed, g, vp.wheelbase, vp.dt);
  ++step_;

  out->step = step_;
  out->t = step_ * vp.dt;
  out->truth = x_true_;
  out->v_true = vp.speed;
  out->g_true = g;
  out->loop = std::max(loop_before, steering_.loop());
  out->v_noisy = vp.speed;
  out->g_noisy = g;
  if (options_.control_noise) {
    out->v_noisy += options_.sigma_v * normal_(control_rng_);
    out->g_noisy += options_.sigma_g * normal_(control_rng_);
  }

  dtsum_ += vp.dt;
  out->observations.clear();
  out->scan = dtsum_ >= options_.dt_observe;
  if (out->scan) {
    dtsum_ = 0.0;
    for (int id = 0; id < static_cast<int>(world_.landmarks.size()); ++id)
      if (landmark_visible(x_true_, world_.landmarks[id], options_.max_range))
        out->observations.push_back({observe_landmark(x_true_, world_.landmarks[id]), id});
    if (options_.sensor_noise) {  // as the simulator: all range noises of the scan, then all bearing noises
      for (Observation& o : out->observations) o.z.x() += options_.sigma_r * normal_(sensor_rng_);
      for (Observation& o : out->observations) o.z.y() += options_.sigma_b * normal_(sensor_rng_);
    }
  }
  return true;
}

TruePath simulate_true_path(const World& world, const SimOptions& options) {
  SimOptions quiet = options;
  quiet.control_noise = false;
  quiet.sensor_noise = false;
  Simulator sim(world, quiet, 0);
  TruePath path;
  path.poses.push_back(Pose2::Zero());
  path.loop.push_back(0);
  path.scan.push_back(0);
  SimStep s;
  while (sim.next(&s)) {
    path.poses.push_back(s.truth);
    path.loop.push_back(s.loop);
    path.scan.push_back(s.scan ? 1 : 0);
  }
  return path;
}

ClosestApproach closest_approach(const TruePath& path, const Point2& p, int loop) {
  ClosestApproach best;
  best.distance = std::numeric_limits<double>::infinity();
  for (size_t k = 1; k < path.poses.size(); ++k) {
    if (path.loop[k] != loop) continue;
    const double d = (path.poses[k].head<2>() - p).norm();
    if (d < best.distance) {
      best.distance = d;
      best.step = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace vinav::slam2d
