// Standstill detection (sliding window statistics) and static coarse alignment.
#include "vinav/estimation/alignment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vinav/sensors/field_check.h"

namespace vinav {

bool StandstillOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("window_s", window_s, Bounds::positive())
      .number("gyro_std_max", gyro_std_max, Bounds::positive())
      .number("accel_std_max", accel_std_max, Bounds::positive())
      .number("gravity_tolerance", gravity_tolerance, Bounds::positive())
      .number("gravity_mps2", gravity_mps2, Bounds::positive())
      .ok();
}

bool AlignmentOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .member("standstill", standstill)
      .number("min_static_s", min_static_s, Bounds::at_least(standstill.window_s), "at least the standstill window")
      .number("search_s", search_s, Bounds::positive())
      .number("yaw_rad", yaw_rad, Bounds::closed(-7.0, 7.0))
      .ok();
}

StandstillDetector::StandstillDetector(StandstillOptions options, double rate_hz) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("StandstillOptions: " + error);
  const int n = std::max(2, static_cast<int>(std::lround(options_.window_s * rate_hz)));
  ring_.resize(n);
}

void StandstillDetector::clear() {
  head_ = count_ = 0;
  sum_.setZero();
  sum_sq_.setZero();
}

void StandstillDetector::push(const ImuSample& s) {
  Eigen::Matrix<double, 6, 1> x;
  x << s.gyro, s.accel;
  const int n = static_cast<int>(ring_.size());
  if (count_ == n) {
    const ImuSample& old = ring_[head_];
    Eigen::Matrix<double, 6, 1> o;
    o << old.gyro, old.accel;
    sum_ -= o;
    sum_sq_ -= o.cwiseProduct(o);
  } else {
    ++count_;
  }
  ring_[head_] = s;
  head_ = (head_ + 1) % n;
  sum_ += x;
  sum_sq_ += x.cwiseProduct(x);
}

Eigen::Vector3d StandstillDetector::mean_gyro() const { return sum_.head<3>() / std::max(count_, 1); }
Eigen::Vector3d StandstillDetector::mean_accel() const { return sum_.tail<3>() / std::max(count_, 1); }

bool StandstillDetector::is_static() const {
  if (count_ < static_cast<int>(ring_.size())) return false;
  const Eigen::Matrix<double, 6, 1> mean = sum_ / count_;
  const Eigen::Matrix<double, 6, 1> var = (sum_sq_ / count_ - mean.cwiseProduct(mean)).cwiseMax(0.0);
  const double g2 = options_.gyro_std_max * options_.gyro_std_max;
  const double a2 = options_.accel_std_max * options_.accel_std_max;
  for (int i = 0; i < 3; ++i)
    if (var[i] > g2 || var[3 + i] > a2) return false;
  return std::abs(mean.tail<3>().norm() - options_.gravity_mps2) < options_.gravity_tolerance;
}

Quat attitude_from_specific_force(const Vec3& f_b, double yaw_rad) {
  // R_w_b f̂_b = e_z; remove the yaw of the minimal rotation, then apply the wanted one.
  const Quat q = Quat::FromTwoVectors(f_b.normalized(), Vec3::UnitZ());
  const Mat3 R = q.toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return (Quat(Eigen::AngleAxisd(yaw_rad - yaw, Vec3::UnitZ())) * q).normalized();
}

AlignmentResult static_coarse_alignment(const std::vector<ImuSample>& imu, const AlignmentOptions& options,
                                        double rate_hz) {
  AlignmentResult res;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("AlignmentOptions: " + error);
  if (imu.empty()) {
    res.reason = "no IMU samples";
    return res;
  }
  StandstillDetector det(options.standstill, rate_hz);
  const Timestamp t_stop = imu.front().t + static_cast<Timestamp>(options.search_s * 1e9);
  const Timestamp window_ns = static_cast<Timestamp>(options.standstill.window_s * 1e9);
  // Extend a run of static windows; the run starts one window before the first static verdict.
  int run_begin = -1, best_begin = -1, best_end = -1;
  for (int i = 0; i < static_cast<int>(imu.size()) && imu[i].t <= t_stop; ++i) {
    det.push(imu[i]);
    if (det.is_static()) {
      if (run_begin < 0) {
        run_begin = i;
        while (run_begin > 0 && imu[i].t - imu[run_begin - 1].t < window_ns) --run_begin;
      }
      best_begin = run_begin;
      best_end = i;
    } else if (run_begin >= 0) {
      if (imu[best_end].t - imu[best_begin].t >= static_cast<Timestamp>(options.min_static_s * 1e9)) break;
      run_begin = -1;
    }
  }
  if (best_begin < 0 ||
      imu[best_end].t - imu[best_begin].t < static_cast<Timestamp>(options.min_static_s * 1e9)) {
    res.reason = "no static window of " + std::to_string(options.min_static_s) + " s in the first " +
                 std::to_string(options.search_s) + " s of the IMU log";
    return res;
  }
  Vec3 sw = Vec3::Zero(), sa = Vec3::Zero();
  for (int i = best_begin; i <= best_end; ++i) sw += imu[i].gyro, sa += imu[i].accel;
  res.samples = best_end - best_begin + 1;
  res.gyro_bias = sw / res.samples;
  res.mean_accel = sa / res.samples;
  res.t_begin = imu[best_begin].t;
  res.t_end = imu[best_end].t;
  res.q_w_b = attitude_from_specific_force(res.mean_accel, options.yaw_rad);
  res.ok = true;
  return res;
}

ImuStart start_from_imu(const std::vector<ImuSample>& imu, const AlignmentResult& align,
                        std::optional<Timestamp> first_measurement_t) {
  if (imu.size() < 2) throw std::invalid_argument("start_from_imu: needs at least two IMU samples");
  ImuStart s;
  if (align.ok) {
    s.x0.t = align.t_end;
    s.x0.q = align.q_w_b;
    s.x0.bg = align.gyro_bias;
    s.sigma_v = 0.01;
    s.kind = "static";
  } else {
    // A moving body: its mean specific force over 0.5 s is gravity plus the mean acceleration, hence the 5°.
    Vec3 f = Vec3::Zero();
    int n = 0;
    for (const ImuSample& x : imu)
      if (x.t - imu.front().t < kLevellingSpanNs) f += x.accel, ++n;
    s.x0.t = first_measurement_t ? std::max(imu.front().t, *first_measurement_t - 1) : imu.front().t;
    s.x0.q = attitude_from_specific_force(f / n, 0.0);
    s.sigma_att = 5.0 * M_PI / 180.0;
    s.kind = "level-from-mean-accel";
  }
  s.x0.t = std::clamp(s.x0.t, imu.front().t, imu.back().t - 1);
  return s;
}

}  // namespace vinav
