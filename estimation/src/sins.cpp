// Quaternion strapdown mechanization with two-sample coning/sculling and its exact one-step error transition.
#include "vinav/estimation/sins.h"

#include <cmath>

#include "vinav/sensors/field_check.h"

namespace vinav {

NavState NavState::boxplus(const Vec15& x) const {
  NavState r = *this;
  r.p += x.segment<3>(kDp);
  r.v += x.segment<3>(kDv);
  r.q = (q * so3_exp(x.segment<3>(kPhi))).normalized();
  r.bg += x.segment<3>(kBg);
  r.ba += x.segment<3>(kBa);
  return r;
}

Vec15 NavState::boxminus(const NavState& o) const {
  Vec15 x;
  x.segment<3>(kDp) = o.p - p;
  x.segment<3>(kDv) = o.v - v;
  x.segment<3>(kPhi) = so3_log(q.conjugate() * o.q);
  x.segment<3>(kBg) = o.bg - bg;
  x.segment<3>(kBa) = o.ba - ba;
  return x;
}

bool SinsOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("gravity_mps2", gravity_mps2, Bounds::open(9.7, 9.9))
      .number("latitude_deg", latitude_deg, Bounds::closed(-90.0, 90.0))
      .number("height_m", height_m, Bounds::open(-1e5, 1e5))
      .number("heading_deg", heading_deg, Bounds::closed(-360.0, 360.0))
      // Not config keys: the filter takes them from the IMU model (gyro_bias_tau, accel_bias_tau).
      .number("gyro_bias_tau_s", gyro_bias_tau_s, Bounds::non_negative())
      .number("accel_bias_tau_s", accel_bias_tau_s, Bounds::non_negative())
      .ok();
}

double normal_gravity(double latitude_deg, double height_m) {
  // WGS-84 Somigliana closed form and the first-order free-air correction.
  const double s2 = std::pow(std::sin(latitude_deg * M_PI / 180.0), 2);
  const double g0 = 9.7803253359 * (1.0 + 0.00193185265241 * s2) / std::sqrt(1.0 - 0.00669437999013 * s2);
  return g0 - 3.086e-6 * height_m;
}

Vec3 earth_rate_in_world(const SinsOptions& o) {
  if (!o.earth_rate) return Vec3::Zero();
  constexpr double kOmega = 7.292115e-5;  // rad/s, WGS-84
  const double lat = o.latitude_deg * M_PI / 180.0, psi = o.heading_deg * M_PI / 180.0;
  // ENU Earth rate (0, Ω cos L, Ω sin L) expressed in W: x at heading ψ (clockwise from north), z up.
  return Vec3(kOmega * std::cos(lat) * std::cos(psi), kOmega * std::cos(lat) * std::sin(psi),
              kOmega * std::sin(lat));
}

SinsOptions with_bias_model(SinsOptions s, const ImuNoiseParams& imu) {
  s.gyro_bias_tau_s = imu.gyro_bias_tau;
  s.accel_bias_tau_s = imu.accel_bias_tau;
  return s;
}

Sins::Sins(SinsOptions options) : options_(options), omega_ie_(earth_rate_in_world(options)) {}

Vec3 Sins::gravity(const Vec3& p) const {
  if (options_.gravity == SinsOptions::Gravity::Constant) return Vec3(0, 0, -options_.gravity_mps2);
  return Vec3(0, 0, -normal_gravity(options_.latitude_deg, options_.height_m + p.z()));
}

void Sins::step(NavState& x, const ImuSample& a, const ImuSample& b, PhiStep* phi) const {
  const double h = static_cast<double>(b.t - a.t) * 1e-9;
  const Vec3 wa = a.gyro - x.bg, wb = b.gyro - x.bg;
  const Vec3 fa = a.accel - x.ba, fb = b.accel - x.ba;
  Vec3 dth1, dth2, dv1, dv2, dth, dv, rot;
  if (options_.coning_sculling) {
    dth1 = h * (3.0 * wa + wb) / 8.0;
    dth2 = h * (wa + 3.0 * wb) / 8.0;
    dv1 = h * (3.0 * fa + fb) / 8.0;
    dv2 = h * (fa + 3.0 * fb) / 8.0;
    dth = dth1 + dth2;
    rot = dth + (2.0 / 3.0) * dth1.cross(dth2);
    const Vec3 dvr = dv1 + dv2;
    dv = dvr + 0.5 * dth.cross(dvr) + (2.0 / 3.0) * (dth1.cross(dv2) + dv1.cross(dth2));
  } else {
    dth = 0.5 * h * (wa + wb);
    rot = dth;
    dv = 0.5 * h * (fa + fb);
  }
  const Mat3 Ra = x.q.toRotationMatrix();
  const Quat q_step = so3_exp(rot);
  const Vec3 g = gravity(x.p);

  if (phi) {
    PhiStep& F = *phi;
    F.h = h;
    const Mat3 I = Mat3::Identity();
    F.phiphi = q_step.toRotationMatrix().transpose();
    Mat3 drot_dbg = -h * I;
    Mat3 ddv_dbg = Mat3::Zero(), ddv_dba = -h * I;
    if (options_.coning_sculling) {
      drot_dbg += (h * h / 12.0) * skew(wb - wa);
      const Vec3 dvr = dv1 + dv2;
      ddv_dbg = 0.5 * h * skew(dvr) + (h / 3.0) * (skew(dv2) - skew(dv1));
      ddv_dba += -0.5 * h * skew(dth) + (h / 3.0) * (skew(dth2) - skew(dth1));
    }
    F.phibg = so3_right_jacobian(rot) * drot_dbg;
    F.vv = I - 2.0 * h * skew(omega_ie_);
    F.vphi = -Ra * skew(dv);
    F.vbg = Ra * ddv_dbg;
    F.vba = Ra * ddv_dba;
    F.pv = 0.5 * h * (I + F.vv);
    F.pphi = 0.5 * h * F.vphi;
    F.pbg = 0.5 * h * F.vbg;
    F.pba = 0.5 * h * F.vba;
    F.fg = ProcessNoise::bias_decay(options_.gyro_bias_tau_s, h);
    F.fa = ProcessNoise::bias_decay(options_.accel_bias_tau_s, h);
  }

  const Vec3 v_new = x.v + Ra * dv + (g - 2.0 * omega_ie_.cross(x.v)) * h;
  x.p += 0.5 * h * (x.v + v_new);
  x.v = v_new;
  if (options_.earth_rate)
    x.q = (so3_exp(-omega_ie_ * h) * x.q * q_step).normalized();
  else
    x.q = (x.q * q_step).normalized();
  if (options_.gyro_bias_tau_s > 0) x.bg *= ProcessNoise::bias_decay(options_.gyro_bias_tau_s, h);
  if (options_.accel_bias_tau_s > 0) x.ba *= ProcessNoise::bias_decay(options_.accel_bias_tau_s, h);
  x.t = b.t;
}

Mat15 PhiStep::matrix() const {
  Mat15 F = Mat15::Identity();
  F.block<3, 3>(kDp, kDv) = pv;
  F.block<3, 3>(kDp, kPhi) = pphi;
  F.block<3, 3>(kDp, kBg) = pbg;
  F.block<3, 3>(kDp, kBa) = pba;
  F.block<3, 3>(kDv, kDv) = vv;
  F.block<3, 3>(kDv, kPhi) = vphi;
  F.block<3, 3>(kDv, kBg) = vbg;
  F.block<3, 3>(kDv, kBa) = vba;
  F.block<3, 3>(kPhi, kPhi) = phiphi;
  F.block<3, 3>(kPhi, kBg) = phibg;
  F.block<3, 3>(kBg, kBg) = fg * Mat3::Identity();
  F.block<3, 3>(kBa, kBa) = fa * Mat3::Identity();
  return F;
}

void PhiStep::apply_left(Mat15& X) const {
  // Top-down: each row block only reads rows at or below itself, which are still the old ones.
  X.middleRows<3>(kDp) += pv * X.middleRows<3>(kDv) + pphi * X.middleRows<3>(kPhi) + pbg * X.middleRows<3>(kBg) +
                          pba * X.middleRows<3>(kBa);
  X.middleRows<3>(kDv) = (vv * X.middleRows<3>(kDv) + vphi * X.middleRows<3>(kPhi) + vbg * X.middleRows<3>(kBg) +
                          vba * X.middleRows<3>(kBa)).eval();
  X.middleRows<3>(kPhi) = (phiphi * X.middleRows<3>(kPhi) + phibg * X.middleRows<3>(kBg)).eval();
  if (fg != 1.0) X.middleRows<3>(kBg) *= fg;
  if (fa != 1.0) X.middleRows<3>(kBa) *= fa;
}

ProcessNoise ProcessNoise::from(const ImuNoiseParams& imu, double gyro_scale, double accel_scale) {
  ProcessNoise n;
  n.gyro_var_rate = std::pow(imu.gyro_noise_density * gyro_scale, 2);
  n.accel_var_rate = std::pow(imu.accel_noise_density * accel_scale, 2);
  n.bg_var_rate = std::pow(imu.gyro_random_walk, 2);
  n.ba_var_rate = std::pow(imu.accel_random_walk, 2);
  n.bg_tau = imu.gyro_bias_tau;
  n.ba_tau = imu.accel_bias_tau;
  return n;
}

void ProcessNoise::add_step(double h, Mat15& Q) const {
  // Accelerometer white noise enters δv with σ²h and, through the trapezoid, δp with h/2 of it.
  const double qv = accel_var_rate * h;
  for (int i = 0; i < 3; ++i) {
    Q(kDv + i, kDv + i) += qv;
    Q(kDp + i, kDv + i) += 0.5 * h * qv;
    Q(kDv + i, kDp + i) += 0.5 * h * qv;
    Q(kDp + i, kDp + i) += 0.25 * h * h * qv;
    Q(kPhi + i, kPhi + i) += gyro_var_rate * h;
    Q(kBg + i, kBg + i) += bias_variance(bg_var_rate, bg_tau, h);
    Q(kBa + i, kBa + i) += bias_variance(ba_var_rate, ba_tau, h);
  }
}

}  // namespace vinav
