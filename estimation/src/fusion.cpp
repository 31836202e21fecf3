// Loose-coupling driver: IMU-rate propagation, measurements at their own stamps, zero-velocity updates and the
// ground-vehicle motion constraint.
#include "vinav/estimation/fusion.h"

#include <chrono>
#include <stdexcept>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/interpolation.h"
#include "vinav/sensors/time.h"

namespace vinav {

bool FusionOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .member("filter", filter)
      .member("coupling", coupling)
      .member("standstill", standstill)
      .number("zupt_sigma_mps", zupt_sigma_mps, Bounds::positive())
      .number("zupt_period_s", zupt_period_s, Bounds::non_negative())
      .number("ground_vehicle_sigma_mps", ground_vehicle_sigma_mps, Bounds::positive())
      .number("ground_vehicle_period_s", ground_vehicle_period_s, Bounds::positive())
      .rule("smooth", !smooth || !coupling_uses_clones(coupling.mode),
            "needs absolute coupling (the smoother does not carry stochastic clones)")
      .ok();
}

Mat15 initial_covariance(double sp, double sv, double sa, const ImuNoiseParams& imu) {
  Vec15 s;
  s << Vec3::Constant(sp), Vec3::Constant(sv), Vec3::Constant(sa), Vec3::Constant(imu.gyro_bias_init_sigma),
      Vec3::Constant(imu.accel_bias_init_sigma);
  return s.cwiseAbs2().asDiagonal();
}

bool take_velocity_and_biases(const std::vector<StateRecord>& states, Timestamp max_dt_ns, NavState* x0) {
  const std::optional<StateRecord> s = nearest_state(states, x0->t, max_dt_ns);
  if (!s) return false;
  x0->v = s->v;
  x0->bg = s->bg;
  x0->ba = s->ba;
  return true;
}

void fix_start_gauge(const Quat& q_w_b, Mat15* P0) {
  constexpr double gauge_sigma_m = 1e-4, gauge_sigma_rad = 1e-4;  // small, to keep P0 positive definite
  P0->block<3, 15>(0, 0).setZero();
  P0->block<15, 3>(0, 0).setZero();
  P0->block<3, 3>(0, 0) = Mat3::Identity() * (gauge_sigma_m * gauge_sigma_m);
  // φ is local (R = R̂·Exp(φ)): the world-frame attitude covariance R Σφ Rᵀ with its z (heading) row and column
  // replaced, rotated back.
  const Mat3 R = q_w_b.toRotationMatrix();
  Mat3 world = R * P0->block<3, 3>(6, 6) * R.transpose();
  world.row(2).setZero();
  world.col(2).setZero();
  world(2, 2) = gauge_sigma_rad * gauge_sigma_rad;
  const Mat3 local = R.transpose() * world * R;
  P0->block<3, 15>(6, 0).setZero();
  P0->block<15, 3>(0, 6).setZero();
  P0->block<3, 3>(6, 6) = local;
}

namespace {
void count(FusionCounts& c, const EpochReport& r) {
  ++c.epochs;
  switch (r.outcome) {
    case EpochReport::Outcome::Applied: ++c.applied; break;
    case EpochReport::Outcome::HuberWeighted: ++c.huber_weighted; break;
    case EpochReport::Outcome::Rejected: ++c.rejected; break;
    case EpochReport::Outcome::Coasting: ++c.coasting; break;
  }
}
void check(const EpochReport& r) {
  if (r.covariance != EpochReport::CovarianceStatus::Ok)
    throw std::runtime_error("filter covariance " +
                             std::string(r.covariance == EpochReport::CovarianceStatus::NotFinite
                                             ? "is not finite"
                                             : "lost positive definiteness") +
                             " at t = " + format_ns_as_seconds(r.t) + " s");
}
}  // namespace

FusionOutput run_loose_fusion(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& meas,
                              const FusionOptions& options, const NavState& x0, const Mat15& P0,
                              const std::function<void(Timestamp)>& progress) {
  FusionObserver observer;
  observer.progress = progress;
  return run_loose_fusion(imu, meas, options, x0, P0, observer);
}

FusionOutput run_loose_fusion(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& meas,
                              const FusionOptions& options, const NavState& x0, const Mat15& P0,
                              const FusionObserver& observer) {
  const auto& progress = observer.progress;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("FusionOptions: " + error);
  FusionOutput out;
  if (imu.size() < 2) throw std::invalid_argument("run_loose_fusion: fewer than two IMU samples");
  if (x0.t < imu.front().t || x0.t >= imu.back().t)
    throw std::invalid_argument("run_loose_fusion: start " + format_ns_as_seconds(x0.t) +
                                " s outside the IMU span");
  const auto t_start = std::chrono::steady_clock::now();
  ErrorStateFilter filter(options.filter);
  CouplingOptions co = options.coupling;
  // The RTS smoother carries no clones: auto falls back to the absolute model for it.
  if (options.smooth && co.mode == CouplingOptions::Mode::Auto) co.mode = CouplingOptions::Mode::Absolute;
  LooseCoupling coupling(co);
  StandstillDetector detector(options.standstill, options.filter.imu.rate_hz);

  // The first sample at or after x0.t; if x0.t falls between samples, start from the interpolated one.
  size_t k = 0;
  while (k < imu.size() && imu[k].t < x0.t) ++k;
  ImuSample first = imu[k];
  if (imu[k].t != x0.t) {
    first = interpolate_imu(imu[k - 1], imu[k], x0.t);
  } else {
    ++k;
  }
  std::vector<TransitionRecord> transitions;
  std::vector<size_t> epoch_record;  // index of each epoch's record in transitions
  if (options.smooth) filter.set_transition_log(&transitions);
  filter.initialize(x0, P0, first);
  if (options.record_imu_rate) {
    out.body.reserve(imu.size() - k + 1);
    out.body.push_back(StampedPose{x0.t, x0.q, x0.p});
  }
  if (observer.body_pose) observer.body_pose(StampedPose{x0.t, x0.q, x0.p});
  size_t mi = 0;
  while (mi < meas.size() && coupling.imu_stamp(meas[mi]) < x0.t) ++mi, ++out.counts.skipped_measurements;
  const Timestamp zupt_period = static_cast<Timestamp>(options.zupt_period_s * 1e9);
  Timestamp last_zupt = x0.t - zupt_period, last_progress = x0.t;
  const Timestamp ground_period = static_cast<Timestamp>(options.ground_vehicle_period_s * 1e9);
  Timestamp last_ground = x0.t;
  detector.push(first);

  auto record_epoch = [&](const EpochReport& r, Timestamp t_cam) {
    check(r);
    count(out.counts, r);
    out.epochs.push_back(r);
    out.epoch_states.push_back(filter.state());
    out.epoch_camera_t.push_back(t_cam);
    if (observer.epoch) observer.epoch(r, filter.state(), t_cam);
    if (options.smooth) epoch_record.push_back(transitions.size() - 1);  // the record this epoch just wrote
    if (options.record_covariance) out.epoch_covariances.push_back(filter.covariance());
  };

  // A measurement at the start itself is applied there (with VO: the anchor, before the SINS has drifted).
  while (mi < meas.size() && coupling.imu_stamp(meas[mi]) == x0.t) {
    record_epoch(coupling.apply(filter, meas[mi]), meas[mi].t_cur);
    ++mi;
  }
  for (; k < imu.size(); ++k) {
    const ImuSample& s = imu[k];
    // Every measurement stamped up to this sample: propagate to its stamp and apply it.
    while (mi < meas.size() && coupling.imu_stamp(meas[mi]) <= s.t) {
      filter.propagate_to(coupling.imu_stamp(meas[mi]), s);
      record_epoch(coupling.apply(filter, meas[mi]), meas[mi].t_cur);
      ++mi;
    }
    filter.propagate(s);
    ++out.counts.imu_samples;
    detector.push(s);
    if (options.zupt && detector.is_static() && s.t - last_zupt >= zupt_period) {
      const EpochReport r = filter.update_auxiliary(
          zero_velocity_measurement(filter.state(), filter.error_dim(), options.zupt_sigma_mps));
      check(r);
      out.zupt_epochs.push_back(r);
      ++out.counts.zupts;
      last_zupt = s.t;
    }
    if (options.ground_vehicle && s.t - last_ground >= ground_period) {
      check(filter.update_auxiliary(
          ground_vehicle_measurement(filter.state(), filter.error_dim(), options.ground_vehicle_sigma_mps)));
      ++out.counts.ground_vehicle_updates;
      last_ground = s.t;
    }
    if (options.record_imu_rate) out.body.push_back(StampedPose{s.t, filter.state().q, filter.state().p});
    if (observer.body_pose) observer.body_pose(StampedPose{s.t, filter.state().q, filter.state().p});
    if (progress && s.t - last_progress >= 1'000'000'000) {
      progress(s.t);
      last_progress = s.t;
    }
  }
  out.counts.skipped_measurements += static_cast<int>(meas.size() - mi);
  if (options.smooth) {
    const SmoothedStates sm = rts_smooth(transitions);
    if (options.record_imu_rate) out.smoothed_body = smooth_trajectory(out.body, transitions, sm);
    for (size_t r : epoch_record) out.smoothed_epoch_states.push_back(sm.states[r]);
  }
  out.reanchors = coupling.reanchors();
  out.cpu_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return out;
}

}  // namespace vinav
