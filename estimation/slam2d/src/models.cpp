// 2-D EKF-SLAM models: bicycle vehicle, range-bearing observation, landmark initialisation, footprint, wrap.
#include "vinav/estimation/slam2d/models.h"

#include <cmath>
#include <stdexcept>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/geometry.h"

namespace vinav::slam2d {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double wrap_angle(double a) {
  // MATLAB mod(a, 2π) = a − floor(a / 2π)·2π, in [0, 2π).
  double m = a - std::floor(a / kTwoPi) * kTwoPi;
  if (m >= kTwoPi) m -= kTwoPi;  // guards rounding for tiny negative a
  if (m > kPi) m -= kTwoPi;
  return m;
}

bool VehicleParams::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("speed", speed, Bounds::positive())
      .number("max_steer", max_steer, Bounds::open(0.0, kPi / 2), "rad")
      .number("steer_rate", steer_rate, Bounds::positive())
      .number("wheelbase", wheelbase, Bounds::positive())
      .number("dt", dt, Bounds::positive())
      .number("at_waypoint", at_waypoint, Bounds::positive())
      .ok();
}

Pose2 predict_vehicle(const Pose2& x, double v, double g, double wheelbase, double dt, Eigen::Matrix3d* Fx,
                      Eigen::Matrix<double, 3, 2>* Fu) {
  const double s = std::sin(x.z() + g), c = std::cos(x.z() + g);
  const double vts = v * dt * s, vtc = v * dt * c;
  if (Fx) *Fx << 1.0, 0.0, -vts, 0.0, 1.0, vtc, 0.0, 0.0, 1.0;
  if (Fu)
    *Fu << dt * c, -vts, dt * s, vtc, dt * std::sin(g) / wheelbase, v * dt * std::cos(g) / wheelbase;
  return Pose2(x.x() + vtc, x.y() + vts, wrap_angle(x.z() + v * dt * std::sin(g) / wheelbase));
}

RangeBearing observe_landmark(const Pose2& x, const Point2& landmark, Eigen::Matrix<double, 2, 3>* Hv,
                              Eigen::Matrix2d* Hl) {
  const double dx = landmark.x() - x.x(), dy = landmark.y() - x.y();
  const double d2 = dx * dx + dy * dy;
  if (!(d2 > 0.0)) throw std::invalid_argument("observe_landmark: landmark coincides with the vehicle");
  const double d = std::sqrt(d2);
  if (Hv) *Hv << -dx / d, -dy / d, 0.0, dy / d2, -dx / d2, -1.0;
  if (Hl) *Hl << dx / d, dy / d, -dy / d2, dx / d2;
  return RangeBearing(d, std::atan2(dy, dx) - x.z());
}

Point2 landmark_from_observation(const Pose2& x, const RangeBearing& z, Eigen::Matrix<double, 2, 3>* Gv,
                                 Eigen::Matrix2d* Gz) {
  const double r = z.x(), a = x.z() + z.y();
  const double s = std::sin(a), c = std::cos(a);
  if (Gv) *Gv << 1.0, 0.0, -r * s, 0.0, 1.0, r * c;
  if (Gz) *Gz << c, -r * s, s, r * c;
  return Point2(x.x() + r * c, x.y() + r * s);
}

bool landmark_visible(const Pose2& x, const Point2& landmark, double max_range) {
  const double dx = landmark.x() - x.x(), dy = landmark.y() - x.y();
  if (!(std::abs(dx) < max_range && std::abs(dy) < max_range)) return false;
  if (!(dx * std::cos(x.z()) + dy * std::sin(x.z()) > 0.0)) return false;
  return dx * dx + dy * dy < max_range * max_range;
}

WaypointSteering::WaypointSteering(const VehicleParams& params, int loops) : params_(params), loops_(loops) {
  if (loops < 1) throw std::invalid_argument("WaypointSteering: loops must be >= 1");
}

}  // namespace vinav::slam2d
